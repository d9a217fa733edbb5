// `occbench merge`: shard folders (generator/shard.h) into one dataset,
// exactly what one process writes: the scene folders, models, models_eval,
// camera.json and dataset.json as the shards hold them (hard links where the
// file system allows, copies otherwise), the COCO export rebuilt in scene
// order with annotation ids renumbered as one run numbers them,
// test_targets_bop19.json (split "test") rebuilt from the merged scenes'
// scene_gt.json and scene_gt_info.json, and MANIFEST.sha256 from the shards'
// verified entries. Written through the DatasetWriter that `generate` writes
// with (dataset/dataset_writer.h), which assembles the COCO export, the test
// targets and the manifest the same way for both, stages the folder and
// renames it into place when whole.
//
// Refused (BadInput, exit 2), naming the shard, when one is missing (an index
// of 0..N-1 that no given folder holds), incomplete (no completion marker,
// missing scenes, files that do not match its own manifest), given twice, or
// made with another shard count, config, seed or occbench version than the
// others (the odd ones out are named; ties go to the lowest index).
//
// A given folder that is not a shard but holds "shard-I-of-N" folders (the
// Slurm launcher's OUT.shards) stands for those folders.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "generator/shard.h"

namespace occ {

struct MergeOptions {
  std::string out;
  bool force = false;
  ShardExpectation expect;  // checked for every shard (index not used)
};

struct MergeSummary {
  int shards = 0;
  int scenes = 0;
  int images = 0;
  int annotations = 0;
  double seconds = 0;
  std::string dataset_hash;
};

MergeSummary MergeShards(const std::vector<std::filesystem::path>& shard_dirs,
                         const MergeOptions& options);

}  // namespace occ
