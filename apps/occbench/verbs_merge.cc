// merge: dataset shards into one dataset (SPEC section 4, scale-out issue).
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/occbench/verbs.h"
#include "generator/merge.h"

namespace occ::app {

void AddMergeVerbs(CLI::App& app, VerbTable& verbs) {
  static std::string out;
  static std::vector<std::string> shards;
  static bool force = false;
  CLI::App* merge = app.add_subcommand(
      "merge",
      "Merge the shards of `generate --shard I/N` (all N of them) into one dataset, byte-identical "
      "to a one-process run. A folder holding shard-I-of-N folders stands for them.");
  merge->add_option("--out", out, "Merged dataset folder")->required();
  merge->add_flag("--force", force, "Replace an existing output dataset");
  merge->add_option("shards", shards, "Shard folders")->required();
  verbs[merge] = [] {
    std::vector<std::filesystem::path> dirs(shards.begin(), shards.end());
    MergeOptions o;
    o.out = out;
    o.force = force;
    const MergeSummary s = MergeShards(dirs, o);
    std::printf("merged %d shards into %s: %d scenes, %d images, %d COCO annotations in %.2f s\n",
                s.shards, out.c_str(), s.scenes, s.images, s.annotations, s.seconds);
    std::printf("dataset: %s\n", s.dataset_hash.c_str());
    return 0;
  };
}

}  // namespace occ::app
