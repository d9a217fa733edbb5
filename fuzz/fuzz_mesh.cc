// Fuzz target: mesh loading (LoadModel, scenes/mesh_loader.h: the header
// prechecks of scenes/mesh_precheck.h, then assimp). The first byte picks
// the file's extension (assimp chooses its reader by it): .ply, .off, .obj,
// .stl; the rest is the file. Bad files must be kBadInput, and a file whose
// header declares more than it holds must be refused before assimp
// allocates for it (-rss_limit_mb catches it otherwise).
//
// assimp is not instrumented: a write past its own buffers is seen by ASan
// only later, when the chunk it hit leaves the quarantine ("CHECK failed:
// ... CHUNK_QUARANTINE"), on another input. With OCC_FUZZ_KEEP_LAST=DIR the
// last 4096 inputs are kept as DIR/NNNN (the execution number mod 4096),
// as the fuzzer gave them, to replay through the gcc build under valgrind
// (TESTING.md).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz/fuzz_common.h"
#include "scenes/mesh_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const kExt[] = {".ply", ".off", ".obj", ".stl"};
  const std::filesystem::path path =
      occ::fuzz::ScratchDir() / (std::string("mesh") + kExt[data[0] % 4]);
  occ::fuzz::WriteBytes(path, data + 1, size - 1);
  static const char* const keep = std::getenv("OCC_FUZZ_KEEP_LAST");
  if (keep && *keep) {
    static unsigned long n = 0;
    char name[32];
    std::snprintf(name, sizeof name, "/%04lu", n++ % 4096);
    occ::fuzz::WriteBytes(std::string(keep) + name, data, size);
  }
  occ::fuzz::RunGuarded([&] {
    const occ::Model m = occ::LoadModel(path.string());
    (void)m;
  });
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return 0;
}
