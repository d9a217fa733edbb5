// Verbs whose implementation lands with later issues: their options are
// declared now (so --help shows the SPEC contract) and running them says so
// with exit status 1.
#include <iostream>
#include <string>

#include "apps/occbench/verbs.h"

namespace occ::app {
namespace {

struct Planned {
  std::string data, out, config, preset, method, detections, estimates, by,
      results, model, scene, image, masks, shard, launcher;
  double view_ratio = 0;
  int views = 0, threads = 0;
  unsigned long long seed = 0;
  bool force = false;
};

void NotYet(CLI::App* sub, VerbTable& verbs, const std::string& issue) {
  verbs[sub] = [name = sub->get_name(), issue]() {
    std::cerr << "occbench " << name << ": not yet available (" << issue
              << ")\n";
    return 1;
  };
}

}  // namespace

void AddPlannedVerbs(CLI::App& app, VerbTable& verbs) {
  static Planned p;  // option storage for the lifetime of main()
  CLI::App* sweep = app.add_subcommand("sweep", "Run a grid of generate, detect, estimate, score");
  sweep->add_option("--config", p.config, "Sweep config JSON")->required();
  sweep->add_option("--out", p.out, "Results folder")->required();
  NotYet(sweep, verbs, "leaderboard issue");

  CLI::App* lb = app.add_subcommand("leaderboard", "index.html, leaderboard.md, leaderboard.csv");
  lb->add_option("--results", p.results, "Results folder")->required();
  lb->add_option("--out", p.out, "Output folder")->required();
  NotYet(lb, verbs, "leaderboard issue");

  CLI::App* show = app.add_subcommand("show", "Overlay picture of one image");
  show->add_option("--data", p.data, "Dataset folder")->required();
  show->add_option("--scene", p.scene, "Scene id")->required();
  show->add_option("--image", p.image, "Image id")->required();
  show->add_option("--detections", p.detections, "Detections file");
  show->add_option("--estimates", p.estimates, "Estimates file");
  show->add_option("--out", p.out, "Output PNG")->required();
  NotYet(show, verbs, "leaderboard issue");

  CLI::App* verify = app.add_subcommand("verify", "Check a dataset's manifest and formats");
  verify->add_option("--data", p.data, "Dataset folder")->required();
  NotYet(verify, verbs, "leaderboard issue");

  CLI::App* merge = app.add_subcommand("merge", "Merge dataset shards");
  merge->add_option("--out", p.out, "Merged dataset folder")->required();
  NotYet(merge, verbs, "scale-out issue");
}

}  // namespace occ::app
