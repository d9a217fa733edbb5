// Shared by the fuzz targets (fuzz/README in TESTING.md): what counts as a
// finding. Bad input must come back as occ::Error of kind kBadInput (what
// apps/ turns into exit status 2); any other exception, a kFailure error, a
// crash, an abort or a sanitizer report is a finding. RunGuarded prints the
// exception and aborts, so that libFuzzer (and the replay main) stop there
// and keep the input.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "util/error.h"

namespace occ::fuzz {

template <typename Fn>
void RunGuarded(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    if (e.kind() == Error::Kind::kBadInput) return;
    std::fprintf(stderr, "fuzz: occ::Error kFailure on bad input: %s\n", e.what());
    std::abort();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: exception other than occ::Error: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz: unknown exception\n");
    std::abort();
  }
}

// A check that must hold for input the reader accepted (round trips).
inline void Require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz: property failed: %s\n", what);
  std::abort();
}

// One scratch folder per process (under TMPDIR), removed at exit, for the
// APIs that take paths.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string tmpl = std::string(tmp && *tmp ? tmp : "/tmp") + "/occ-fuzz-XXXXXX";
    if (!mkdtemp(tmpl.data())) {
      std::perror("fuzz: mkdtemp");
      std::abort();
    }
    static struct Remover {
      std::filesystem::path p;
      ~Remover() {
        std::error_code ec;
        std::filesystem::remove_all(p, ec);
      }
    } remover{tmpl};
    return std::filesystem::path(tmpl);
  }();
  return dir;
}

inline void WriteBytes(const std::filesystem::path& path, const uint8_t* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
}

}  // namespace occ::fuzz
