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
#include "cluster/slurm.h"

namespace occ {

struct SlurmSweepOptions {
  std::filesystem::path out;
  bool force = false;
  cluster::SlurmSettings slurm;  // threads: each task's --threads
};

// 0 when every task and cell ended well, 1 otherwise (failed tasks are named
// with their logs, failed cells with their messages); Failure when sbatch
// cannot submit.
int SweepOnSlurm(const SweepConfig& config, const SlurmSweepOptions& options, std::ostream& out);

}  // namespace occ
