#include "bench/sweep_slurm.h"

#include <ostream>

#include "bench/result_file.h"
#include "cluster/slurm.h"
#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

int SweepOnSlurm(const SweepConfig& config, const SlurmSweepOptions& o, std::ostream& out) {
  const fs::path work = fs::absolute(o.out).lexically_normal();
  // A bundled config by name, a file by its absolute path: the tasks may
  // start in another folder.
  const std::string source = fs::is_regular_file(config.source)
                                 ? fs::absolute(config.source).lexically_normal().string()
                                 : config.source;
  cluster::ArrayJob job;
  job.name = "occbench-sweep-" + config.name;
  job.work_dir = work / "slurm";
  job.chdir = work;
  cluster::ApplySettings(o.slurm, &job);
  for (const SweepDataset& d : config.datasets) {
    std::string cmd = cluster::ShellQuote(o.slurm.executable) + " sweep --config " +
                      cluster::ShellQuote(source) + " --out " + cluster::ShellQuote(work.string()) +
                      " --dataset " + cluster::ShellQuote(d.name);
    if (o.slurm.threads > 0) cmd += " --threads " + std::to_string(o.slurm.threads);
    if (o.force) cmd += " --force";
    job.commands.push_back(cmd);
  }
  if (o.slurm.dry_run) {
    out << cluster::SbatchScript(job);
    return 0;
  }
  cluster::LaunchOptions lo = o.slurm.launch;
  lo.on_submit = [&](const std::string& id) {
    out << "submitted " << job.name << " as job " << id << ": " << job.commands.size()
        << " tasks (one per dataset), script " << cluster::ScriptPath(job).string() << "\n";
    out.flush();
  };
  const cluster::ArrayResult r = cluster::Run(job, lo);
  int status = 0;
  for (const cluster::TaskResult* t : r.failed()) {
    out << "FAILED " << t->Describe() << " (dataset " << config.datasets.at(t->index).name << ")\n";
    status = 1;
  }
  // The cells, as their result files say.
  const SweepPlan plan = PlanSweep(config, work);
  int ok = 0, failed = 0, missing = 0;
  for (const SweepCell& c : plan.cells) {
    if (!fs::exists(c.result)) {
      ++missing;
      continue;
    }
    const ResultFile res = ReadResult(c.result);
    if (res.status == "ok") {
      ++ok;
    } else {
      ++failed;
      out << "FAILED " << c.id << ": " << res.error << "\n";
    }
  }
  out << "sweep " << config.name << " on Slurm (job " << r.job_id << ", " << r.seconds
      << " s): " << plan.cells.size() << " cells, " << ok << " ok, " << failed << " failed, "
      << missing << " missing\nresults: " << (work / "results").string() << "\n";
  if (failed > 0 || missing > 0) status = 1;
  return status;
}

}  // namespace occ
