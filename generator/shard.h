// Dataset shards (scale-out issue): `generate --shard I/N` writes the scenes
// whose index is I mod N, each file byte-identical to the same file of a
// one-process run (every draw is a pure function of (seed, scene, view,
// purpose), SPEC section 2), into a shard folder:
//
//   SHARD/dataset.json              as the whole dataset's (same bytes)
//   SHARD/models/..., models_eval/..., camera.json
//                                   all models, the camera (every shard
//                                   writes them, the same bytes)
//   SHARD/SPLIT/SSSSSS/...          the shard's scenes only
//   SHARD/coco/instances_SPLIT.json the shard's images and annotations,
//                                   annotation ids counted within the shard
//   SHARD/test_targets_bop19.json   split "test": the shard's scenes' targets
//   SHARD/MANIFEST.sha256           the files above
//   SHARD/shard.json                what the shard is; written last, so it
//                                   is the completion marker
//
// shard.json:
//   {"format": "occbench-shard/1", "index": I, "count": N, "seed": S,
//    "occbench_version": "...", "config": {resolved config}, "split": "test",
//    "scenes": [I, I + N, ...], "manifest_sha256": "<sha256 of MANIFEST>"}
//
// A shard folder is itself written through a staging folder, so a killed
// task leaves "SHARD.tmp-XXXXXX" and no SHARD.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dataset/json_util.h"
#include "dataset/manifest.h"

namespace occ {

inline constexpr char kShardFormat[] = "occbench-shard/1";
inline constexpr char kShardRecordName[] = "shard.json";

struct ShardSpec {
  int index = 0;
  int count = 1;
};

// "I/N" with 0 <= I < N <= 100000; BadInput naming `field` otherwise.
ShardSpec ParseShardSpec(const std::string& text, const std::string& field = "--shard");

// The scenes of shard I/N among `scenes` scenes: I, I + N, ...
std::vector<int> ShardScenes(const ShardSpec& shard, int scenes);

// "shard-I-of-N" (the folder name the Slurm launcher uses).
std::string ShardDirName(const ShardSpec& shard);
// I and N from a folder name "shard-I-of-N", or nullopt.
std::optional<ShardSpec> ParseShardDirName(const std::string& name);

struct ShardRecord {
  ShardSpec shard;
  uint64_t seed = 0;
  std::string occbench_version;
  Json config = Json::object();  // resolved, as in dataset.json
  std::string split;
  std::vector<int> scenes;
  std::string manifest_sha256;
};

std::string EncodeShardRecord(const ShardRecord& r);
// BadInput naming the file and the field.
ShardRecord DecodeShardRecord(const std::string& text, const std::string& file);

// What a shard folder should be (for --resume and merge); fields left empty
// or unset are not checked.
struct ShardExpectation {
  std::optional<ShardSpec> shard;
  std::optional<uint64_t> seed;
  std::optional<Json> config;
  std::string occbench_version;
};

struct ShardCheck {
  bool ok = false;
  std::string problem;                  // why not, one line: "incomplete: no shard.json ..."
  bool has_record = false;              // shard.json could be read
  ShardRecord record;                   // when it could
  std::vector<ManifestEntry> manifest;  // the shard's MANIFEST.sha256, when ok
};

// Checks a shard folder: present, completion marker, every file as its own
// manifest says (re-hashing them), the scenes its index and the config call
// for, and (when given) the expectation. Never throws for a bad shard.
ShardCheck CheckShard(const std::filesystem::path& dir, const ShardExpectation& expect = {});

}  // namespace occ
