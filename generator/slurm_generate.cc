#include "generator/slurm_generate.h"

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <ostream>

#include "cluster/slurm.h"
#include "dataset/atomic_io.h"
#include "dataset/layout.h"
#include "occbench/version.h"
#include "util/error.h"

namespace occ {
namespace fs = std::filesystem;

namespace {

constexpr char kShardsFormat[] = "occbench-shards/1";
constexpr char kShardsRecordName[] = "shards.json";
constexpr char kConfigName[] = "config.json";

fs::path Abs(const fs::path& p) { return fs::absolute(p).lexically_normal(); }

}  // namespace

int GenerateOnSlurm(const GeneratorConfig& config, const SlurmGenerateOptions& o,
                    std::ostream& out) {
  if (o.shards < 1) throw BadInput("", "--shards", "expected a shard count >= 1");
  if (o.out.empty()) throw BadInput("", "--out", "expected the output folder");
  fs::path target = Abs(o.out);
  if (target.filename().empty()) target = target.parent_path();  // "out/"
  const fs::path shards_dir = target.string() + ".shards";
  const fs::path record_path = shards_dir / kShardsRecordName;
  const fs::path config_path = shards_dir / kConfigName;
  const int n = o.shards;

  ShardExpectation expect;
  expect.seed = config.seed;
  expect.config = Json::parse(ToJson(config).dump());
  expect.occbench_version = OCCBENCH_VERSION_STRING;

  cluster::ArrayJob job;
  job.name = "occbench-" + config.name;
  job.work_dir = shards_dir / "slurm";
  cluster::ApplySettings(o.slurm, &job);
  std::vector<fs::path> shard_dirs;
  for (int i = 0; i < n; ++i) {
    const ShardSpec spec{i, n};
    shard_dirs.push_back(shards_dir / ShardDirName(spec));
    // Every task generates from the one resolved config (the launcher's
    // --preset or --config with --seed and --visibility applied).
    std::string cmd = cluster::ShellQuote(o.slurm.executable) + " generate --config " +
                      cluster::ShellQuote(config_path.string());
    cmd += " --shard " + std::to_string(i) + "/" + std::to_string(n);
    if (o.slurm.threads > 0) cmd += " --threads " + std::to_string(o.slurm.threads);
    cmd += " --force --out " + cluster::ShellQuote(shard_dirs.back().string());
    job.commands.push_back(cmd);
  }

  std::error_code ec;
  if (fs::exists(target, ec) && !o.force && !o.slurm.dry_run)
    throw BadInput(target.string(), "--out", "exists; --force replaces it");
  const bool have_shards = fs::exists(shards_dir, ec);
  if (have_shards && !o.resume && !o.force && !o.slurm.dry_run)
    throw BadInput(shards_dir.string(), "--out",
                   "holds the shards of an earlier run: --resume finishes it, --force starts over");
  if (have_shards && o.resume) {
    if (!fs::exists(record_path, ec))
      throw BadInput(
          shards_dir.string(), "",
          std::string("not a shards folder (no ") + kShardsRecordName + "): cannot resume");
    const Json rec = LoadJsonFile(record_path);
    const JsonField f(rec, record_path.string());
    const int count = f["count"].Int(1);
    if (count != n)
      throw BadInput(record_path.string(), "count",
                     "holds " + std::to_string(count) + " shards, --shards asks for " +
                         std::to_string(n) + ": resume with --shards " + std::to_string(count) +
                         ", or --force to start over");
    if (f["config"].json() != *expect.config || f["seed"].Uint64() != config.seed)
      throw BadInput(record_path.string(), "config",
                     "the shards were made with another config or seed: --force starts over");
  }

  // A job of an earlier run that is still going would race the resubmission.
  const fs::path job_id_path = job.work_dir / "job-id";
  if (have_shards && (o.resume || o.force) && fs::exists(job_id_path, ec)) {
    std::string id = ReadFileBytes(job_id_path);
    while (!id.empty() && std::isspace(static_cast<unsigned char>(id.back()))) id.pop_back();
    if (!id.empty() && cluster::JobActive(id, o.slurm.launch))
      throw BadInput(job_id_path.string(), "",
                     "slurm job " + id +
                         " of the earlier run is still running: wait for it, or "
                         "`scancel " +
                         id + "`, then run this again");
  }

  // What to run: everything, or (resume) the shards that are not complete.
  std::vector<int> run;
  for (int i = 0; i < n; ++i) {
    if (have_shards && o.resume) {
      ShardExpectation e = expect;
      e.shard = ShardSpec{i, n};
      const ShardCheck c = CheckShard(shard_dirs[i], e);
      if (c.ok) continue;
      out << "shard " << i << "/" << n << ": " << c.problem << ": resubmitting\n";
    }
    run.push_back(i);
  }
  job.run = run;

  if (o.slurm.dry_run) {
    if (run.empty()) {
      out << "# every shard in " << shards_dir.string() << " is complete: nothing to submit\n";
      return 0;
    }
    out << cluster::SbatchScript(job);
    return 0;
  }

  if (have_shards && o.force && !o.resume) {
    if (fs::exists(record_path, ec) || fs::is_empty(shards_dir, ec)) {
      fs::remove_all(shards_dir, ec);
      if (ec) throw Failure("cannot remove " + shards_dir.string() + ": " + ec.message());
    } else {
      throw BadInput(shards_dir.string(), "--force",
                     std::string("refusing to remove a folder without ") + kShardsRecordName);
    }
  }
  fs::create_directories(shards_dir, ec);
  if (ec) throw Failure("cannot create " + shards_dir.string() + ": " + ec.message());
  {
    Json rec;
    rec["format"] = kShardsFormat;
    rec["count"] = n;
    rec["seed"] = config.seed;
    rec["config"] = *expect.config;
    WriteFileAtomic(record_path, rec.dump(2) + "\n");
    WriteFileAtomic(config_path, ToJson(config).dump(2) + "\n");
  }

  double array_seconds = 0;
  if (run.empty()) {
    out << "every shard in " << shards_dir.string() << " is complete: nothing to submit\n";
  } else {
    // Stale shard folders and staging folders of killed tasks go first.
    for (int i : run) {
      fs::remove_all(shard_dirs[i], ec);
      const std::string prefix = shard_dirs[i].filename().string() + ".tmp-";
      for (fs::directory_iterator it(shards_dir, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().filename().string().compare(0, prefix.size(), prefix) == 0)
          fs::remove_all(it->path(), ec);
    }
    cluster::LaunchOptions lo = o.slurm.launch;
    lo.on_submit = [&](const std::string& id) {
      WriteFileAtomic(job_id_path, id + "\n");
      out << "submitted slurm job " << id << ": " << run.size() << " of " << n
          << " shard tasks (script " << cluster::ScriptPath(job).string() << ", logs "
          << (job.work_dir / "logs").string() << ")" << std::endl;
    };
    const cluster::ArrayResult r = cluster::Run(job, lo);
    array_seconds = r.seconds;
    if (!r.ok()) {
      std::string msg = "slurm job " + r.job_id + ": " + std::to_string(r.failed().size()) +
                        " of " + std::to_string(r.tasks.size()) + " shard tasks did not finish:";
      for (const cluster::TaskResult* t : r.failed()) msg += "\n  " + t->Describe();
      msg += "\nnothing merged; --resume resubmits the missing shards";
      throw Failure(msg);
    }
    out << "slurm job " << r.job_id << ": " << r.tasks.size() << " tasks done in " << std::fixed
        << std::setprecision(2) << r.seconds << " s" << std::endl;
  }

  MergeOptions mo;
  mo.out = target.string();
  mo.force = o.force;
  mo.expect = expect;
  const MergeSummary m = MergeShards(shard_dirs, mo);
  out << "merged " << m.shards << " shards into " << target.string() << ": " << m.scenes
      << " scenes, " << m.images << " images, " << m.annotations << " COCO annotations in "
      << std::fixed << std::setprecision(2) << m.seconds << " s";
  if (array_seconds > 0)
    out << " (array job " << array_seconds << " s, " << std::setprecision(1)
        << m.images / (array_seconds + m.seconds) << " img/s overall)";
  out << "\ndataset: " << m.dataset_hash << "\n";
  return 0;
}

}  // namespace occ
