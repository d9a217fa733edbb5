// TGA textures without OpenImageIO: the kinds that mesh textures are in
// practice (the assimp test models' duckCM.tga and X/*.tga): true colour at
// 24 bits and grey at 8 bits, uncompressed or run-length encoded, no colour
// map, no alpha bits, rows stored top-down or bottom-up.
//
// Why: loading OpenImageIO (image_oiio.h) costs every process that reads a
// texture 0.3 to 0.5 s of CPU, more than generating the whole `duck-train`
// preset's frames takes on one core (BENCHMARKS.md, issue 17). The values
// are OpenImageIO's (LoadLinearImage gives the same floats either way; a
// test compares them on every kind above and on the bundled duck's texture).
// Anything else (colour-mapped, 15/16/32-bit, alpha, right-to-left, damaged
// or truncated data) is left to OpenImageIO, which reads every TGA and
// reports what is wrong with a damaged one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace occ {
namespace render {

struct Image8 {
  int width = 0, height = 0, channels = 0;  // channels: 3 (RGB) or 1 (grey)
  std::vector<uint8_t> data;                // row 0 at the top, interleaved
};

inline constexpr size_t kTgaHeader = 18;

// Whether an 18-byte TGA header is of a kind above (DecodeTga may still find
// the data after it damaged).
bool TgaHeaderIsDecodable(const uint8_t* header);

// Decodes a TGA file of the kinds above into *out. Returns false, with *out
// unspecified, for any other bytes: not TGA, another kind, or damaged. At
// most 2^28 samples (LoadLinearImage's limit).
bool DecodeTga(const uint8_t* data, size_t size, Image8* out);

}  // namespace render
}  // namespace occ
