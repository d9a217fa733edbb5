// Fuzz target: generator configs as `generate --config FILE` reads them
// (LoadGeneratorConfig, generator/config.h): the strict reader, every
// field's range check, and {"preset": NAME, ...} merged into a bundled
// preset. A config it accepts must resolve (ToJson) to a config that reads
// back to the same resolved config (dataset.json is read that way).
#include <cstddef>
#include <cstdint>
#include <string>

#include "dataset/json_util.h"
#include "fuzz/fuzz_common.h"
#include "generator/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::filesystem::path path = occ::fuzz::ScratchDir() / "config.json";
  occ::fuzz::WriteBytes(path, data, size);
  occ::fuzz::RunGuarded([&] {
    const occ::GeneratorConfig c = occ::LoadGeneratorConfig(path.string());
    const std::string resolved = occ::ToJson(c).dump();
    const occ::GeneratorConfig again =
        occ::ParseGeneratorConfig(occ::ParseJson(resolved, "resolved"), "resolved");
    occ::fuzz::Require(occ::ToJson(again).dump() == resolved,
                       "ToJson(Parse(ToJson(c))) == ToJson(c)");
  });
  return 0;
}
