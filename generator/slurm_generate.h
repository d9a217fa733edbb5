// `occbench generate ... --launcher slurm --shards N`: the dataset as N
// shards run as one Slurm array job (cluster/slurm.h), then merged.
//
//   OUT.shards/shards.json          what the shards are for (count, config, seed)
//   OUT.shards/config.json          the resolved config (ToJson): every task
//                                   runs `generate --config` on it
//   OUT.shards/shard-I-of-N/        shard I (generator/shard.h), one array task
//   OUT.shards/slurm/job.sbatch     the array script; logs/task-I.log, status/
//   OUT                             the merged dataset (generator/merge.h)
//
// OUT.shards sits beside --out and must be on a file system the compute
// nodes share with the submitting host. An existing OUT.shards is refused
// unless --resume (keep the complete shards, resubmit the missing or
// incomplete ones) or --force (start over). A task that fails is reported
// with its log path (occ::Error kFailure: exit 1) and nothing is merged;
// --resume then resubmits only the shards that are not complete.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "cluster/slurm.h"
#include "generator/config.h"
#include "generator/merge.h"

namespace occ {

struct SlurmGenerateOptions {
  std::string out;
  int shards = 1;
  bool force = false;
  bool resume = false;
  cluster::SlurmSettings slurm;  // threads: each task's --threads
};

// Returns the exit status (0); throws occ::Error for bad input (2) and for
// failed tasks or a failed submission (1). Messages go to `out`.
int GenerateOnSlurm(const GeneratorConfig& config, const SlurmGenerateOptions& options,
                    std::ostream& out);

}  // namespace occ
