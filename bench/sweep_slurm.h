// `occbench sweep ... --launcher slurm`: the sweep's cells as one Slurm
// array job (cluster/slurm.h), a task per dataset (each runs
// `occbench sweep --config C --out OUT --dataset NAME`, so no two tasks
// share a step), then a summary of the result files. OUT must be on a file
// system the compute nodes share with the submitting host; the job's script,
// logs and exit markers are in OUT/slurm/. Rerunning is resuming: the
// steps that completed are skipped by the sweep's own cache.
#pragma once

#include <iosfwd>
#include <string>

#include "bench/sweep.h"

namespace occ {

struct SlurmSweepOptions {
  std::filesystem::path out;
  std::string executable;  // the occbench binary the tasks run
  int threads = 0;         // per task (and --cpus-per-task); 0: all cores
  bool force = false;
  bool dry_run = false;  // print the sbatch script, submit nothing
  std::string partition, time_limit;
  bool progress = false;
  double poll_seconds = 2;
  std::string sbatch = "sbatch", squeue = "squeue";
};

// 0 when every task and cell ended well, 1 otherwise (failed tasks are named
// with their logs, failed cells with their messages); Failure when sbatch
// cannot submit.
int SweepOnSlurm(const SweepConfig& config, const SlurmSweepOptions& options,
                 std::ostream& out);

}  // namespace occ
