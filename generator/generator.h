// `occbench generate`: writes a dataset (SPEC section 3) from a config.
//
// The dataset is written into a staging folder beside --out and renamed into
// place when whole; an existing output folder is refused unless force. Bytes
// depend only on the config and the seed, never on the thread count. With a
// shard, the folder holds that shard's scenes (see generator/shard.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "generator/config.h"
#include "generator/shard.h"

namespace occ {

struct GenerateOptions {
  std::string out;
  bool force = false;
  int threads = 0;        // 0: all cores
  bool progress = false;  // a progress line on stderr (terminals only)
  // Where the config came from (a file, a preset, options): errors name it.
  ConfigOrigin origin;
  // Shard I/N (generator/shard.h): only the scenes s with s mod N = I, and a
  // shard record (shard.json) written last. Unset: the whole dataset.
  std::optional<ShardSpec> shard;
};

struct GenerateSummary {
  int scenes = 0;
  int images = 0;
  int annotations = 0;
  double seconds = 0;
  std::string dataset_hash;  // sha256 of MANIFEST.sha256
};

GenerateSummary Generate(const GeneratorConfig& config, const GenerateOptions& options);

}  // namespace occ
