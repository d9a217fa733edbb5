// sweep and leaderboard (SPEC section 4): argument parsing and dispatch to
// bench/sweep.h and bench/leaderboard.h.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "apps/occbench/launcher_options.h"
#include "apps/occbench/verbs.h"
#include "bench/leaderboard.h"
#include "bench/sweep.h"
#include "bench/sweep_slurm.h"
#include "generator/config.h"
#include "occbench/version.h"
#include "util/error.h"

namespace occ::app {
namespace {

struct SweepArgs {
  std::string config, out;
  std::vector<std::string> datasets;
  int threads = 0;
  bool force = false, list = false;
  LauncherArgs launch;  // --launcher slurm and its options (launcher_options.h)
};

struct LeaderboardArgs {
  std::string results, out;
};

int RunSweepVerb(const SweepArgs& a) {
  if (a.list) {
    for (const BundledSweep& b : BundledSweeps()) {
      std::printf("%s: %s\n", b.name.c_str(), b.description.c_str());
    }
    return 0;
  }
  if (a.config.empty() || a.out.empty()) {
    throw BadInput("", "--config/--out", "give --config FILE|NAME and --out DIR");
  }
  const SweepConfig config = LoadSweepConfig(a.config);
  // Every generator config the sweep will generate, before any folder is
  // made (an unknown preset or a bad override field: exit 2 now, not a
  // failed generate step later).
  CheckSweepDatasets(
      config, [](const Json& j, const std::string& file) { ResolveGeneratorConfig(j, file); });
  if (!a.launch.launcher.empty()) {
    if (!a.datasets.empty()) {
      throw BadInput("", "--dataset", "the Slurm launcher runs every dataset (one task each)");
    }
    SlurmSweepOptions so;
    so.out = a.out;
    so.force = a.force;
    so.slurm = LaunchSettings(a.launch, a.threads);
    return SweepOnSlurm(config, so, std::cout);
  }
  cluster::CheckUnlaunched(a.launch.slurm);
  SweepOptions o;
  o.out = a.out;
  o.exe = SelfExe();
  o.version = OCCBENCH_VERSION;
  o.threads = a.threads;
  o.force = a.force;
  o.progress = ProgressWanted();
  o.datasets = a.datasets;
  const SweepSummary s = RunSweep(config, o);
  std::printf(
      "sweep %s: %d cells (%d rewritten, %d failed); steps: %d ran, %d "
      "unchanged, %d failed; %.1f s\nresults: %s\n",
      config.name.c_str(), s.cells, s.cells_rerun, s.cells_failed, s.steps_run, s.steps_skipped,
      s.steps_failed, s.seconds, (std::filesystem::path(a.out) / "results").c_str());
  for (const std::string& f : s.failed) std::printf("FAILED %s\n", f.c_str());
  return s.cells_failed > 0 ? 1 : 0;
}

int RunLeaderboardVerb(const LeaderboardArgs& a) {
  const LeaderboardTables t = WriteLeaderboard(a.results, a.out);
  std::cout << t.markdown;
  std::printf("\nwrote %s\n", std::filesystem::absolute(std::filesystem::path(a.out) / "index.html")
                                  .lexically_normal()
                                  .c_str());
  return 0;
}

struct DemoArgs {
  std::string out = "occbench-demo";
  int threads = 0;
};

// The main job: the bundled `demo` sweep (generate, detect, estimate,
// score), then the leaderboard of its results.
int RunDemoVerb(const DemoArgs& a) {
  SweepArgs s;
  s.config = "demo";
  s.out = a.out;
  s.threads = a.threads;
  std::printf("occbench demo: the `demo` sweep into %s (a small version of the `paper` sweep)\n",
              a.out.c_str());
  std::fflush(stdout);
  const int rc = RunSweepVerb(s);
  LeaderboardArgs l;
  l.results = (std::filesystem::path(a.out) / "results").string();
  l.out = (std::filesystem::path(a.out) / "leaderboard").string();
  std::printf("\n");
  RunLeaderboardVerb(l);
  return rc;
}

}  // namespace

void AddSweepVerbs(CLI::App& app, VerbTable& verbs) {
  static SweepArgs s;
  std::string names;
  for (const BundledSweep& b : BundledSweeps()) names += (names.empty() ? "" : ", ") + b.name;
  CLI::App* sweep =
      app.add_subcommand("sweep",
                         "Run a grid of generate, detect, estimate and score; unchanged cells are "
                         "skipped. Bundled configs: " +
                             names);
  sweep->add_option("--config", s.config, "Sweep config JSON, or a bundled name");
  sweep->add_option("--out", s.out, "Sweep folder (results in OUT/results)");
  sweep->add_option("--dataset", s.datasets, "Run only the cells of this dataset (repeatable)");
  sweep->add_option("--threads", s.threads, "Worker threads per step (0: all cores)")
      ->check(CLI::Range(0, 1024));
  sweep->add_flag("--force", s.force, "Rerun every step, even unchanged ones");
  sweep->add_flag("--list", s.list, "List the bundled sweep configs");
  AddLauncherOptions(sweep, &s.launch, "the cells as an sbatch array job, a task per dataset");
  verbs[sweep] = [] { return RunSweepVerb(s); };

  static LeaderboardArgs l;
  CLI::App* lb = app.add_subcommand("leaderboard", "index.html, leaderboard.md, leaderboard.csv");
  lb->add_option("--results", l.results, "Results folder (searched recursively)")->required();
  lb->add_option("--out", l.out, "Output folder")->required();
  verbs[lb] = [] { return RunLeaderboardVerb(l); };

  static DemoArgs d;
  CLI::App* demo = app.add_subcommand(
      "demo",
      "The main job on the embedded default: the bundled `demo` sweep (generate, detect, "
      "estimate, score) and its leaderboard");
  demo->add_option("--out", d.out, "Output folder (default occbench-demo)");
  demo->add_option("--threads", d.threads, "Worker threads per step (0: all cores)")
      ->check(CLI::Range(0, 1024));
  verbs[demo] = [] { return RunDemoVerb(d); };
}

}  // namespace occ::app
