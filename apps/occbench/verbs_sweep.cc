// sweep and leaderboard (SPEC section 4).
#include <string>

#include "apps/occbench/verbs.h"

namespace occ::app {

void AddSweepVerbs(CLI::App& app, VerbTable& verbs) {
  static std::string config, out, results, lb_out;
  CLI::App* sweep = app.add_subcommand("sweep", "Run a grid of generate, detect, estimate, score");
  sweep->add_option("--config", config, "Sweep config JSON")->required();
  sweep->add_option("--out", out, "Results folder")->required();
  NotYetAvailable(sweep, verbs, "leaderboard issue");

  CLI::App* lb = app.add_subcommand("leaderboard", "index.html, leaderboard.md, leaderboard.csv");
  lb->add_option("--results", results, "Results folder")->required();
  lb->add_option("--out", lb_out, "Output folder")->required();
  NotYetAvailable(lb, verbs, "leaderboard issue");
}

}  // namespace occ::app
