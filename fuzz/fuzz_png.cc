// Fuzz target: the PNG reader of dataset images (dataset/png_io.h, libpng):
// the same bytes decoded as an RGB image (rgb/), a mask (mask/, mask_visib/)
// and a depth image (depth/). Corrupt files, wrong kinds and images too
// large to hold must be kBadInput; a decoded image's buffer matches its size.
#include <cstddef>
#include <cstdint>
#include <string>

#include "dataset/png_io.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  occ::fuzz::RunGuarded([&] {
    const occ::ImageRgb8 im = occ::DecodePngRgb8(bytes, "fuzz.png");
    occ::fuzz::Require(im.data.size() == size_t{3} * im.width * im.height, "rgb8 size");
  });
  occ::fuzz::RunGuarded([&] {
    const occ::ImageGray8 im = occ::DecodePngGray8(bytes, "fuzz.png");
    occ::fuzz::Require(im.data.size() == size_t{1} * im.width * im.height, "gray8 size");
  });
  occ::fuzz::RunGuarded([&] {
    const occ::ImageGray16 im = occ::DecodePngGray16(bytes, "fuzz.png");
    occ::fuzz::Require(im.data.size() == size_t{1} * im.width * im.height, "gray16 size");
  });
  return 0;
}
