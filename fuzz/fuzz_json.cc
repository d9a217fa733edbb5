// Fuzz target: the strict JSON reader (ParseJson, dataset/json_util.h) that
// every config, method file and dataset file goes through: syntax errors,
// nesting deeper than kMaxJsonDepth and duplicate keys must be kBadInput.
// What it accepts must dump and parse back to the same value.
#include <cstddef>
#include <cstdint>
#include <string>

#include "dataset/json_util.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  occ::fuzz::RunGuarded([&] {
    const occ::Json j = occ::ParseJson(text, "fuzz.json");
    const occ::Json again = occ::ParseJson(j.dump(), "fuzz.json (dumped)");
    occ::fuzz::Require(again == j, "ParseJson(dump(j)) == j");
  });
  return 0;
}
