// On a real one-node Slurm cluster (tests/cluster/slurm_cluster.sh, started
// for each test and stopped after it, even when it fails): datasets
// generated as 4 shards of an array job and merged are byte-identical to a
// one-process run; a task killed mid-run is reported with its log, merge
// refuses naming its shard, and --resume completes the dataset; the
// launcher reports a failing task's exit status and log.
//
// Skipped (not failed) where the cluster cannot exist: not root, or Debian's
// slurm-wlm and munge not installed (`make deps`).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "cluster/slurm.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"

namespace occ::test {
namespace {

namespace fs = std::filesystem;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The cups preset (16 to 19 cups, 640x480, 2 samples) with 4 scenes of 8
// views instead of 2 of 60, so that each of 4 shards holds a scene and the
// suite stays short.
const char* kCupsSmall = R"({"preset": "cups", "name": "cups-small", "scenes": 4,
  "camera": {"views": 8}})";

class SlurmCluster : public ::testing::Test {
 protected:
  // `name` in the test's own temporary folder.
  fs::path Temp(const std::string& name) const { return tmp_.path() / name; }

  fs::path CupsSmallConfig() const {
    const fs::path p = Temp("occ_slurm_cups_small.json");
    std::ofstream(p) << kCupsSmall;
    return p;
  }

  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "the test cluster runs as root";
    for (const char* prog : {"/usr/sbin/munged", "/usr/sbin/slurmctld", "/usr/sbin/slurmd"})
      if (!fs::exists(prog)) GTEST_SKIP() << prog << " not installed (make deps: slurm-wlm, munge)";
    state_ = fs::path(::testing::TempDir()) / ("occ_slurm_state_" + std::to_string(getpid()));
    fs::remove_all(state_);
    const RunResult r = Shell(std::string("'") + OCC_SLURM_CLUSTER_SCRIPT + "' start '" +
                              state_.string() + "' " + std::to_string(getpid()));
    ASSERT_EQ(r.status, 0) << r.out;
    started_ = true;
    setenv("SLURM_CONF", (state_ / "slurm.conf").c_str(), 1);
  }
  void TearDown() override {
    if (!started_) return;
    const RunResult r =
        Shell(std::string("'") + OCC_SLURM_CLUSTER_SCRIPT + "' stop '" + state_.string() + "'");
    EXPECT_EQ(r.status, 0) << r.out;
    unsetenv("SLURM_CONF");
    if (!HasFailure()) fs::remove_all(state_);
  }

  // generate as N shards through the launcher, and the same in one process:
  // the merged MANIFEST.sha256 is the one-process one, byte for byte.
  void ExpectShardedIsOneProcess(const std::string& source, const std::string& name) {
    const fs::path one = Temp("occ_slurm_" + name + "_one"), out = Temp("occ_slurm_" + name);
    ASSERT_EQ(Occbench("generate " + source + " --seed 11 --out " + one.string()).status, 0);
    const RunResult r = Occbench("generate " + source +
                                 " --seed 11 --launcher slurm --shards 4 "
                                 "--poll 0.2 --out " +
                                 out.string());
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_TRUE(Has(r.out, "4 tasks done")) << r.out;
    const std::string manifest = ReadText(one / "MANIFEST.sha256");
    ASSERT_FALSE(manifest.empty());
    EXPECT_EQ(ReadText(out / "MANIFEST.sha256"), manifest);
    EXPECT_EQ(Shell("cd '" + out.string() + "' && sha256sum --quiet -c MANIFEST.sha256").status, 0);
    for (int i = 0; i < 4; ++i)
      EXPECT_EQ(ReadText(out.string() + ".shards/slurm/status/task-" + std::to_string(i) + ".exit"),
                "0\n");
    fs::remove_all(one);
    fs::remove_all(out);
    fs::remove_all(out.string() + ".shards");
  }

  TempFolder tmp_{"occ_slurm_test"};
  fs::path state_;
  bool started_ = false;
};

TEST_F(SlurmCluster, TinyAsFourShardsIsTheOneProcessDataset) {
  ExpectShardedIsOneProcess("--preset tiny", "tiny");
}

TEST_F(SlurmCluster, CupsAsFourShardsIsTheOneProcessDataset) {
  const fs::path cfg = CupsSmallConfig();
  ExpectShardedIsOneProcess("--config " + cfg.string(), "cups");
  fs::remove(cfg);
}

TEST_F(SlurmCluster, KilledTaskIsNamedMergeRefusesResumeCompletes) {
  const fs::path cfg = CupsSmallConfig();
  const fs::path one = Temp("occ_slurm_kill_one"), out = Temp("occ_slurm_kill");
  const fs::path shards = out.string() + ".shards";
  ASSERT_EQ(Occbench("generate --config " + cfg.string() + " --out " + one.string()).status, 0);

  // The launcher in the background; task 1 cancelled once it has begun
  // writing its shard (its staging folder exists).
  RunResult launched;
  std::thread launcher([&] {
    launched = Occbench("generate --config " + cfg.string() +
                            " --launcher slurm --shards 4 --poll 0.2 --out " + out.string(),
                        400);
  });
  bool killed = false;
  const auto t0 = std::chrono::steady_clock::now();
  while (!killed && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
    std::error_code ec;
    for (fs::directory_iterator it(shards, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().filename().string().rfind("shard-1-of-4.tmp-", 0) != 0) continue;
      std::istringstream ids(Shell("squeue -h -r -o %i").out);
      for (std::string id; std::getline(ids, id);)
        if (id.size() > 2 && id.compare(id.size() - 2, 2, "_1") == 0)
          killed = Shell("scancel " + id).status == 0;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  launcher.join();
  const std::string& text = launched.out;
  ASSERT_TRUE(killed) << "task 1 was never seen running: " << text;
  // The launcher: exit 1, naming the task and its log.
  EXPECT_EQ(launched.status, 1) << text;
  EXPECT_TRUE(Has(text, "task 1: killed")) << text;
  EXPECT_TRUE(Has(text, shards.string() + "/slurm/logs/task-1.log")) << text;
  EXPECT_FALSE(fs::exists(out));
  // The other shards are complete.
  for (int i : {0, 2, 3})
    EXPECT_TRUE(fs::exists(shards / ("shard-" + std::to_string(i) + "-of-4") / "shard.json")) << i;
  EXPECT_FALSE(fs::exists(shards / "shard-1-of-4"));

  // merge refuses, naming shard 1.
  std::string all;
  for (int i = 0; i < 4; ++i)
    all += " " + (shards / ("shard-" + std::to_string(i) + "-of-4")).string();
  const fs::path merged = Temp("occ_slurm_kill_merged");
  const RunResult m = Occbench("merge --out " + merged.string() + all);
  EXPECT_EQ(m.status, 2) << m.out;
  EXPECT_TRUE(Has(m.out, "shard 1/4")) << m.out;
  EXPECT_TRUE(Has(m.out, (shards / "shard-1-of-4").string())) << m.out;
  EXPECT_FALSE(fs::exists(merged));

  // --resume resubmits shard 1 only and completes the dataset.
  const RunResult r =
      Occbench("generate --config " + cfg.string() +
               " --launcher slurm --shards 4 --poll 0.2 --resume --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(Has(r.out, "1 of 4 shard tasks")) << r.out;
  EXPECT_TRUE(Has(r.out, "shard 1/4: missing")) << r.out;
  EXPECT_EQ(ReadText(out / "MANIFEST.sha256"), ReadText(one / "MANIFEST.sha256"));
  // A second --resume finds nothing to do (and --force replaces the output).
  const RunResult again =
      Occbench("generate --config " + cfg.string() +
               " --launcher slurm --shards 4 --resume --force --out " + out.string());
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_TRUE(Has(again.out, "nothing to submit")) << again.out;
  EXPECT_EQ(ReadText(out / "MANIFEST.sha256"), ReadText(one / "MANIFEST.sha256"));
  // Without --resume or --force an earlier run's shards are refused.
  fs::remove_all(out);
  const RunResult refused = Occbench("generate --config " + cfg.string() +
                                     " --launcher slurm --shards 4 --out " + out.string());
  EXPECT_EQ(refused.status, 2) << refused.out;
  EXPECT_TRUE(Has(refused.out, "--resume")) << refused.out;
  for (const auto& p : {one, out, shards, merged}) fs::remove_all(p);
  fs::remove(cfg);
}

TEST_F(SlurmCluster, LauncherReportsAFailedTaskWithItsLog) {
  occ::cluster::ArrayJob job;
  job.name = "occ-test";
  job.work_dir = Temp("occ_slurm_launcher");
  job.commands = {"echo fine", "echo 'about to fail' >&2; exit 3", "printf '%s' \"$SLURM_CONF\""};
  occ::cluster::LaunchOptions o;
  o.poll_seconds = 0.1;
  std::string submitted;
  o.on_submit = [&](const std::string& id) { submitted = id; };
  const occ::cluster::ArrayResult r = occ::cluster::Run(job, o);
  EXPECT_EQ(r.job_id, submitted);
  ASSERT_EQ(r.tasks.size(), 3u);
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.failed().size(), 1u);
  const occ::cluster::TaskResult& bad = *r.failed()[0];
  EXPECT_EQ(bad.index, 1);
  EXPECT_EQ(bad.exit_status, 3);
  EXPECT_TRUE(Has(bad.Describe(), "task 1: failed with exit status 3")) << bad.Describe();
  EXPECT_TRUE(Has(bad.Describe(), (job.work_dir / "logs/task-1.log").string())) << bad.Describe();
  EXPECT_EQ(ReadText(job.work_dir / "logs/task-1.log"), "about to fail\n");
  EXPECT_EQ(ReadText(job.work_dir / "logs/task-0.log"), "fine\n");
  // The tasks saw the caller's environment (SLURM_CONF here).
  EXPECT_EQ(ReadText(job.work_dir / "logs/task-2.log"), std::getenv("SLURM_CONF"));

  // Resubmitting only task 1, now fixed.
  job.commands[1] = "echo fixed";
  job.run = {1};
  const occ::cluster::ArrayResult again = occ::cluster::Run(job, o);
  ASSERT_EQ(again.tasks.size(), 1u);
  EXPECT_TRUE(again.ok()) << again.tasks[0].Describe();
  EXPECT_EQ(ReadText(job.work_dir / "logs/task-1.log"), "fixed\n");
  EXPECT_EQ(ReadText(job.work_dir / "logs/task-0.log"), "fine\n");  // untouched
  fs::remove_all(job.work_dir);
}

// `sweep --launcher slurm`: a task per dataset; the cells' results are the
// ones a local sweep writes (same dataset hashes and metrics), and a rerun
// through Slurm skips every step and rewrites no result.
TEST_F(SlurmCluster, SweepAsArrayJobMatchesALocalSweep) {
  const fs::path dir = Temp("occ_slurm_sweep");
  fs::create_directories(dir);
  const fs::path config = dir / "sweep.json";
  std::ofstream(config) << R"({"format": "occbench-sweep/1", "name": "slurm-tiny",
    "datasets": [{"name": "a", "preset": "tiny", "seed": 3},
                 {"name": "b", "preset": "tiny", "seed": 4, "override": {"camera": {"views": 6}}}],
    "detectors": ["ellipse-unc"], "estimators": ["e-var"], "view_ratios": [1, 0.5]})";
  const fs::path on_slurm = dir / "slurm", local = dir / "local";
  const RunResult r = Occbench("sweep --config " + config.string() + " --out " + on_slurm.string() +
                               " --launcher slurm --poll 0.2 --threads 2");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(Has(r.out, "6 cells, 6 ok, 0 failed, 0 missing")) << r.out;
  for (int i = 0; i < 2; ++i)
    EXPECT_EQ(ReadText(on_slurm / ("slurm/status/task-" + std::to_string(i) + ".exit")), "0\n");
  const RunResult l =
      Occbench("sweep --config " + config.string() + " --out " + local.string() + " --threads 2");
  ASSERT_EQ(l.status, 0) << l.out;
  std::map<std::string, std::string> first;
  for (const char* f : {"a/detect-ellipse-unc.json", "a/estimate-e-var-all.json",
                        "a/estimate-e-var-ratio-0.5.json", "b/detect-ellipse-unc.json",
                        "b/estimate-e-var-all.json", "b/estimate-e-var-ratio-0.5.json"}) {
    const std::string s = ReadText(on_slurm / "results" / f), m = ReadText(local / "results" / f);
    ASSERT_FALSE(s.empty()) << f;
    first[f] = s;
    // Same dataset, same metrics; only paths (in commands) and timing differ.
    const nlohmann::json js = nlohmann::json::parse(s), jm = nlohmann::json::parse(m);
    EXPECT_EQ(js.at("dataset"), jm.at("dataset")) << f;
    EXPECT_EQ(js.at("metrics"), jm.at("metrics")) << f;
    EXPECT_EQ(js.at("status"), "ok") << f;
  }
  const RunResult again = Occbench("sweep --config " + config.string() + " --out " +
                                   on_slurm.string() + " --launcher slurm --poll 0.2");
  ASSERT_EQ(again.status, 0) << again.out;
  for (const auto& [f, bytes] : first) EXPECT_EQ(ReadText(on_slurm / "results" / f), bytes) << f;
  EXPECT_TRUE(Has(ReadText(on_slurm / "slurm/logs/task-0.log"), "0 ran"))
      << ReadText(on_slurm / "slurm/logs/task-0.log");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace occ::test
