// Fuzz target: detections files (DecodeDetections, dataset/detections_file.h),
// what `score`, `estimate` and `show` read. Accepted files must encode and
// decode back to the same bytes, and every detection must give a scorer's
// ellipse (DetectionEllipse) without throwing.
#include <cstddef>
#include <cstdint>
#include <string>

#include "dataset/detections_file.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  occ::fuzz::RunGuarded([&] {
    const occ::DetectionsFile f = occ::DecodeDetections(text, "fuzz.json");
    (void)occ::CarriesCategories(f);
    for (const occ::Detection& d : f.detections) {
      (void)occ::DetectionEllipse(d);
    }
    const std::string encoded = occ::EncodeDetections(f);
    const occ::DetectionsFile again = occ::DecodeDetections(encoded, "fuzz.json (encoded)");
    occ::fuzz::Require(occ::EncodeDetections(again) == encoded,
                       "Encode(Decode(Encode(f))) == Encode(f)");
  });
  return 0;
}
