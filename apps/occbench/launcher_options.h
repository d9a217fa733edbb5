// The `--launcher slurm` options that generate and sweep share: one set of
// flags (registered by AddLauncherOptions), one check for flags given
// without the launcher (cluster::CheckUnlaunched) and one way to fill in
// what a launch needs besides them (LaunchSettings).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

#include "cluster/slurm.h"
#include "generator/progress.h"
#include "util/error.h"

namespace occ::app {

struct LauncherArgs {
  std::string launcher;  // "" (run here) or "slurm"
  cluster::SlurmSettings slurm;
};

// --launcher (what its tasks are: `tasks`), --partition, --time, --dry-run
// and --poll.
inline void AddLauncherOptions(CLI::App* verb, LauncherArgs* a, const std::string& tasks) {
  verb->add_option("--launcher", a->launcher, "Run on a cluster: 'slurm' (" + tasks + ")")
      ->check(CLI::IsMember({"slurm"}));
  verb->add_option("--partition", a->slurm.partition,
                   "Slurm partition (--launcher slurm; default: the cluster's)");
  verb->add_option("--time", a->slurm.time_limit,
                   "Slurm time limit per task, e.g. 30 or 2:00:00 (--launcher slurm)");
  verb->add_flag("--dry-run", a->slurm.dry_run,
                 "Print the sbatch script instead of submitting it (--launcher slurm)");
  verb->add_option("--poll", a->slurm.launch.poll_seconds,
                   "Seconds between squeue polls (--launcher slurm)")
      ->check(CLI::Range(0.05, 600.0));
}

// This executable, so that tasks and steps run the same occbench.
inline std::string SelfExe() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw Failure("cannot find the occbench executable (/proc/self/exe): " + ec.message());
  return p.string();
}

// The settings of a launch: the flags, each task's --threads, this
// executable, and progress when wanted (generator/progress.h ProgressWanted).
inline cluster::SlurmSettings LaunchSettings(const LauncherArgs& a, int threads) {
  cluster::SlurmSettings s = a.slurm;
  s.threads = threads;
  s.executable = SelfExe();
  s.launch.progress = ProgressWanted();
  return s;
}

}  // namespace occ::app
