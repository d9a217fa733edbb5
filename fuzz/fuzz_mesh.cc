// Fuzz target: mesh loading (LoadModel, scenes/mesh_loader.h: the header
// prechecks of scenes/mesh_precheck.h, then assimp). The first byte picks
// the file's extension (assimp chooses its reader by it): .ply, .off, .obj,
// .stl; the rest is the file. Bad files must be kBadInput, and a file whose
// header declares more than it holds must be refused before assimp
// allocates for it (-rss_limit_mb catches it otherwise).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_common.h"
#include "scenes/mesh_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const kExt[] = {".ply", ".off", ".obj", ".stl"};
  const std::filesystem::path path =
      occ::fuzz::ScratchDir() / (std::string("mesh") + kExt[data[0] % 4]);
  occ::fuzz::WriteBytes(path, data + 1, size - 1);
  occ::fuzz::RunGuarded([&] {
    const occ::Model m = occ::LoadModel(path.string());
    (void)m;
  });
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return 0;
}
