#include "dataset/sha256.h"

#include <openssl/evp.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "util/error.h"

namespace occ {

namespace {
EVP_MD_CTX* Ctx(void* p) { return static_cast<EVP_MD_CTX*>(p); }
}  // namespace

Sha256::Sha256() : ctx_(EVP_MD_CTX_new()) {
  if (ctx_ == nullptr || EVP_DigestInit_ex(Ctx(ctx_), EVP_sha256(), nullptr) != 1) {
    EVP_MD_CTX_free(Ctx(ctx_));
    throw Failure("SHA-256: cannot initialise OpenSSL digest");
  }
}

Sha256::~Sha256() { EVP_MD_CTX_free(Ctx(ctx_)); }

void Sha256::Update(const void* data, size_t size) {
  if (EVP_DigestUpdate(Ctx(ctx_), data, size) != 1) {
    throw Failure("SHA-256: digest update failed");
  }
}

std::array<uint8_t, 32> Sha256::Finish() {
  std::array<uint8_t, 32> out{};
  unsigned int n = 0;
  if (EVP_DigestFinal_ex(Ctx(ctx_), out.data(), &n) != 1 || n != 32) {
    throw Failure("SHA-256: digest finalisation failed");
  }
  return out;
}

std::string ToHex(const uint8_t* data, size_t size) {
  static const char kDigits[] = "0123456789abcdef";
  std::string out(2 * size, '0');
  for (size_t i = 0; i < size; ++i) {
    out[2 * i] = kDigits[data[i] >> 4];
    out[2 * i + 1] = kDigits[data[i] & 15];
  }
  return out;
}

std::string Sha256Hex(std::string_view bytes) {
  Sha256 h;
  h.Update(bytes);
  const auto d = h.Finish();
  return ToHex(d.data(), d.size());
}

std::string Sha256FileHex(const std::filesystem::path& path) {
  // A file of a dataset: a named pipe, a device or a socket there is not
  // one, and opening a pipe that no process writes to would block for ever.
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw BadInput(
        path.string(), "",
        std::string("expected a file, found ") + (S_ISFIFO(st.st_mode)  ? "a named pipe"
                                                  : S_ISDIR(st.st_mode) ? "a folder"
                                                                        : "no regular file"));
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (f == nullptr) {
    throw BadInput(path.string(), "",
                   std::string("cannot open for reading: ") + std::strerror(errno));
  }
  Sha256 h;
  constexpr size_t kChunk = 1 << 18;
  const std::unique_ptr<char[]> buf(new char[kChunk]);  // not zero-filled
  size_t n;
  while ((n = std::fread(buf.get(), 1, kChunk, f.get())) > 0) {
    h.Update(buf.get(), n);
  }
  if (std::ferror(f.get()) != 0) throw BadInput(path.string(), "", "read error");
  const auto d = h.Finish();
  return ToHex(d.data(), d.size());
}

}  // namespace occ
