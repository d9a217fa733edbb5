// Fuzz target: renderer/tga.h's decoder of TGA textures. Any bytes either
// decode to an image whose buffer matches its size and whose header the
// kind check accepts, or are refused (false: the caller hands the file to
// OpenImageIO); never a crash, an overread or an allocation past 2^28
// samples.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_common.h"
#include "renderer/tga.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  occ::render::Image8 im;
  if (occ::render::DecodeTga(data, size, &im)) {
    occ::fuzz::Require(size >= occ::render::kTgaHeader && occ::render::TgaHeaderIsDecodable(data),
                       "decoded a header it refuses");
    occ::fuzz::Require(im.channels == 1 || im.channels == 3, "channels");
    occ::fuzz::Require(im.data.size() == size_t{1} * im.width * im.height * im.channels, "size");
  }
  return 0;
}
