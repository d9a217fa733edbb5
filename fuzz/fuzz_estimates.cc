// Fuzz target: estimates files (DecodeEstimates, dataset/estimates_file.h),
// what `score --estimates` reads. Accepted files must encode and decode back
// to the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "dataset/estimates_file.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  occ::fuzz::RunGuarded([&] {
    const occ::EstimatesFile f = occ::DecodeEstimates(text, "fuzz.json");
    const std::string encoded = occ::EncodeEstimates(f);
    const occ::EstimatesFile again = occ::DecodeEstimates(encoded, "fuzz.json (encoded)");
    occ::fuzz::Require(occ::EncodeEstimates(again) == encoded,
                       "Encode(Decode(Encode(f))) == Encode(f)");
  });
  return 0;
}
