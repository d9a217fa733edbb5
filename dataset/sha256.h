// SHA-256 (FIPS 180-4) through OpenSSL's libcrypto, as lowercase hex.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace occ {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void Update(const void* data, size_t size);
  void Update(std::string_view bytes) { Update(bytes.data(), bytes.size()); }
  // The digest; the object is then spent.
  std::array<uint8_t, 32> Finish();

 private:
  void* ctx_;  // EVP_MD_CTX*
};

std::string ToHex(const uint8_t* data, size_t size);

// Hex digest of bytes.
std::string Sha256Hex(std::string_view bytes);

// Hex digest of a file's bytes, read in chunks. BadInput naming the file when
// it cannot be read.
std::string Sha256FileHex(const std::filesystem::path& path);

}  // namespace occ
