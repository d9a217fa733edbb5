// merge: dataset shards into one dataset (SPEC section 4, scale-out issue);
// annotate: an occbench dataset from a BOP dataset (issue 15). Both write a
// dataset through the DatasetWriter.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/occbench/verbs.h"
#include "generator/bop_annotate.h"
#include "generator/merge.h"
#include "generator/progress.h"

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

  static AnnotateBopOptions a;
  CLI::App* annotate = app.add_subcommand(
      "annotate",
      "An occbench dataset from a BOP dataset (LM-O, IC-BIN, YCB-V, ...), which is only read: its "
      "split's files (hard links or copies), MVEE ellipsoids of its models, cameras in a world "
      "frame, instances, GT ellipses and ellipsoids, COCO export, dataset.json, MANIFEST.sha256");
  annotate->add_option("--bop", a.bop, "The BOP dataset's folder (holding models/ and SPLIT/)")
      ->required();
  annotate->add_option("--out", a.out, "Output dataset folder")->required();
  annotate->add_option("--split", a.split, "The split folder: test, train, val or any name")
      ->capture_default_str();
  annotate->add_option("--models", a.models, "models or models_eval: whose PLYs give the MVEEs")
      ->capture_default_str();
  annotate->add_option("--targets", a.targets,
                       "A test targets file (e.g. test_targets_bop19.json, relative to --bop): "
                       "only the images it lists");
  annotate
      ->add_option("--objects", a.objects,
                   "Only these obj_ids' GTs (e.g. --objects 9: LM-O's duck); the others stay "
                   "in the images, unannotated")
      ->delimiter(',');
  annotate
      ->add_option("--pose-tolerance-mm", a.pose_tolerance_mm,
                   "Largest disagreement of an instance's world position across images in a "
                   "static scene")
      ->capture_default_str();
  annotate->add_option("--threads", a.threads, "Threads (0: all cores)")->capture_default_str();
  annotate->add_flag("--force", a.force, "Replace an existing output dataset");
  verbs[annotate] = [] {
    a.progress = ProgressWanted();
    const AnnotateBopSummary s = AnnotateBop(a);
    std::printf(
        "annotated %s into %s: %d scenes (%d static), %d images, %d GTs, %d instances "
        "(worst disagreement %.3f mm) in %.2f s\n",
        a.bop.c_str(), a.out.c_str(), s.scenes, s.static_scenes, s.images, s.gts, s.instances,
        s.worst_disagreement_mm, s.seconds);
    std::printf("dataset: %s\n", s.dataset_hash.c_str());
    return 0;
  };
}

}  // namespace occ::app
