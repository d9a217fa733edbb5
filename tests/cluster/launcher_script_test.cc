// The Slurm launcher's script writer, with no cluster: what the sbatch script
// says (array range, log and marker paths, partition, time limit, one case
// per task), and `generate --launcher slurm --dry-run` printing it and
// writing nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cluster/slurm.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"
#include "util/error.h"

namespace {

namespace fs = std::filesystem;
using occ::cluster::ArrayJob;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(LauncherScript, ArrayRangeLogsMarkersAndOptions) {
  ArrayJob job;
  job.name = "my job";
  job.work_dir = "/shared/work";
  job.commands = {"echo zero", "echo one", "echo two", "echo three"};
  job.partition = "gpu";
  job.time_limit = "1:30:00";
  job.cpus_per_task = 4;
  job.chdir = "/shared/data";
  job.sbatch_options = {"--mem=8G"};
  const std::string s = occ::cluster::SbatchScript(job);
  EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u) << s;
  EXPECT_TRUE(Has(s, "\n#SBATCH --job-name=my_job\n")) << s;
  EXPECT_TRUE(Has(s, "\n#SBATCH --array=0-3\n")) << s;
  EXPECT_TRUE(Has(s, "\n#SBATCH --output=/shared/work/logs/task-%a.log\n")) << s;
  EXPECT_TRUE(Has(s, "\n#SBATCH --partition=gpu\n")) << s;
  EXPECT_TRUE(Has(s, "\n#SBATCH --time=1:30:00\n")) << s;
  EXPECT_TRUE(Has(s, "\n#SBATCH --cpus-per-task=4\n")) << s;
  EXPECT_TRUE(Has(s, "\n#SBATCH --chdir=/shared/data\n")) << s;
  EXPECT_TRUE(Has(s, "\n#SBATCH --export=ALL\n")) << s;
  EXPECT_TRUE(Has(s, "\n#SBATCH --mem=8G\n")) << s;
  // Every #SBATCH line comes before the first command (sbatch stops reading
  // them there).
  EXPECT_LT(s.rfind("#SBATCH"), s.find("set -u")) << s;
  EXPECT_TRUE(Has(s, "status_dir=/shared/work/status\n")) << s;
  EXPECT_TRUE(Has(s, "\"$status_dir/task-$task.started\"")) << s;
  EXPECT_TRUE(Has(s, "\"$status_dir/task-$task.exit\"")) << s;
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(Has(s, "  " + std::to_string(i) + ") (\n    " + job.commands[i]));
  EXPECT_EQ(occ::cluster::LogPath(job, 2), fs::path("/shared/work/logs/task-2.log"));
  EXPECT_EQ(occ::cluster::ExitMarkerPath(job, 2), fs::path("/shared/work/status/task-2.exit"));

  // A resubmission runs only the given indices; no partition or time: the
  // cluster's defaults.
  job.run = {3, 1};
  job.partition.clear();
  job.time_limit.clear();
  const std::string r = occ::cluster::SbatchScript(job);
  EXPECT_TRUE(Has(r, "\n#SBATCH --array=1,3\n")) << r;
  EXPECT_FALSE(Has(r, "--partition")) << r;
  EXPECT_FALSE(Has(r, "--time")) << r;
  EXPECT_FALSE(Has(r, "echo zero")) << r;
  EXPECT_TRUE(Has(r, "echo three")) << r;
}

TEST(LauncherScript, RangesQuotingAndBadJobs) {
  EXPECT_EQ(occ::cluster::ArrayRange({0, 1, 2, 3}), "0-3");
  EXPECT_EQ(occ::cluster::ArrayRange({5, 0, 2, 3, 4, 9}), "0,2-5,9");
  EXPECT_EQ(occ::cluster::ArrayRange({7}), "7");
  EXPECT_EQ(occ::cluster::ShellQuote("/a/b-c.d"), "/a/b-c.d");
  EXPECT_EQ(occ::cluster::ShellQuote("it's"), "'it'\\''s'");
  EXPECT_EQ(occ::cluster::ShellQuote("a b"), "'a b'");
  EXPECT_EQ(occ::cluster::ShellQuote(""), "''");

  ArrayJob job;
  job.name = "j";
  job.work_dir = "/w";
  EXPECT_THROW(occ::cluster::SbatchScript(job), occ::Error);  // no commands
  job.commands = {"true"};
  job.run = {1};
  EXPECT_THROW(occ::cluster::SbatchScript(job), occ::Error);  // no command 1
  job.run.clear();
  job.work_dir = "/w with space";
  EXPECT_THROW(occ::cluster::SbatchScript(job), occ::Error);
  job.work_dir = "/w%a";
  EXPECT_THROW(occ::cluster::SbatchScript(job), occ::Error);
  job.work_dir = "/w";
  job.time_limit = "1 hour";
  EXPECT_THROW(occ::cluster::SbatchScript(job), occ::Error);
  job.time_limit = "60";
  job.partition = "a;b";
  EXPECT_THROW(occ::cluster::SbatchScript(job), occ::Error);
  job.partition = "batch";
  EXPECT_NO_THROW(occ::cluster::SbatchScript(job));
}

using occ::test::Occbench;
using occ::test::RunResult;

TEST(LauncherScript, GenerateDryRunPrintsTheScriptAndWritesNothing) {
  const fs::path out = fs::path(::testing::TempDir()) / "occ_dry_run";
  fs::remove_all(out);
  const RunResult r = Occbench(
      "generate --preset tiny --seed 3 --launcher slurm --shards 4 "
      "--partition short --time 20 --dry-run --out " +
      out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string shards = out.string() + ".shards";
  EXPECT_TRUE(Has(r.out, "#SBATCH --array=0-3\n")) << r.out;
  EXPECT_TRUE(Has(r.out, "#SBATCH --partition=short\n")) << r.out;
  EXPECT_TRUE(Has(r.out, "#SBATCH --time=20\n")) << r.out;
  EXPECT_TRUE(Has(r.out, "#SBATCH --output=" + shards + "/slurm/logs/task-%a.log\n")) << r.out;
  // Every task generates from the resolved config the launcher writes into
  // OUT.shards (--seed and --visibility applied), not from the options.
  for (int i = 0; i < 4; ++i) {
    const std::string shard = std::to_string(i) + "/4";
    EXPECT_TRUE(Has(r.out, " generate --config " + shards + "/config.json --shard " + shard +
                               " --force --out " + shards + "/shard-" + std::to_string(i) +
                               "-of-4\n"))
        << r.out;
  }
  EXPECT_FALSE(Has(r.out, "--preset")) << r.out;
  EXPECT_FALSE(Has(r.out, "--seed")) << r.out;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(shards));
  // --threads reaches each task and its --cpus-per-task.
  const RunResult t = Occbench(
      "generate --preset tiny --launcher slurm --shards 2 --threads 3 "
      "--dry-run --out " +
      out.string());
  ASSERT_EQ(t.status, 0) << t.out;
  EXPECT_TRUE(Has(t.out, "#SBATCH --cpus-per-task=3\n")) << t.out;
  EXPECT_TRUE(Has(t.out, "--shard 1/2 --threads 3 --force")) << t.out;
  // --shard and --launcher together, or --launcher without --shards: usage.
  EXPECT_EQ(
      Occbench("generate --preset tiny --launcher slurm --shards 2 --shard 0/2 --dry-run --out " +
               out.string())
          .status,
      2);
  EXPECT_EQ(
      Occbench("generate --preset tiny --launcher slurm --dry-run --out " + out.string()).status,
      2);
  EXPECT_EQ(
      Occbench("generate --preset tiny --launcher pbs --shards 2 --out " + out.string()).status, 2);
  EXPECT_EQ(
      Occbench("generate --preset tiny --launcher slurm --shards 2 --time 'one hour' --dry-run "
               "--out " +
               out.string())
          .status,
      2);
}

// A launch writes the resolved config into OUT.shards before it submits:
// with no sbatch to submit to (sbatch and squeue replaced by `false`
// through PATH), the launch fails, and OUT.shards/config.json is the config
// of `generate --preset tiny --seed 5 --visibility 0.2:0.9` as resolved,
// the one dataset.json of that command holds.
TEST(LauncherScript, LaunchWritesTheResolvedConfigTheTasksRun) {
  const occ::test::TempFolder tmp("occ_launch_config");
  const fs::path bin = tmp.path() / "bin";
  fs::create_directories(bin);
  for (const char* prog : {"sbatch", "squeue"}) {
    const fs::path p = bin / prog;
    {
      std::FILE* f = std::fopen(p.c_str(), "w");
      std::fputs("#!/bin/sh\nexit 1\n", f);
      std::fclose(f);
    }
    fs::permissions(p, fs::perms::owner_all);
  }
  const fs::path out = tmp.path() / "ds";
  const RunResult r = occ::test::Shell("PATH='" + bin.string() + ":'\"$PATH\" '" + OCC_BINARY +
                                       "' generate --preset tiny --seed 5 --visibility 0.2:0.9 "
                                       "--launcher slurm --shards 2 --out '" +
                                       out.string() + "' 2>&1");
  EXPECT_EQ(r.status, 1) << r.out;  // sbatch failed
  const std::string written = occ::test::ReadText(out.string() + ".shards/config.json");
  ASSERT_FALSE(written.empty()) << r.out;
  const fs::path one = tmp.path() / "one";
  ASSERT_EQ(
      Occbench("generate --preset tiny --seed 5 --visibility 0.2:0.9 --out " + one.string()).status,
      0);
  const nlohmann::json config = nlohmann::json::parse(written);
  EXPECT_EQ(config, nlohmann::json::parse(occ::test::ReadText(one / "dataset.json")).at("config"));
  EXPECT_EQ(config.at("seed"), 5);
  EXPECT_EQ(config.at("visibility").at("range"), nlohmann::json::parse("[0.2, 0.9]"));
  EXPECT_EQ(config.at("visibility").at("mode"), "sequence");
}

}  // namespace
