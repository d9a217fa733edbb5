// `occbench sweep` end to end on the tiny preset: caching (a rerun changes
// nothing; a changed input reruns exactly the affected cells), the result
// files' contents (dataset hash, command that reproduces the cell), failed
// cells, bad configs.
#include "bench/sweep.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

#include "bench/result_file.h"
#include "dataset/atomic_io.h"
#include "dataset/json_util.h"
#include "dataset/sha256.h"
#include "tests/common/cli.h"

namespace occ::test {
namespace {

namespace fs = std::filesystem;

// A sweep over the tiny preset: datasets a and b (b with 6 views), the box
// and ellipse-unc detectors, ellipse-plus on all and half of the views.
Json TinySweep() {
  return Json::parse(R"({
    "format": "occbench-sweep/1", "name": "tiny",
    "datasets": [
      {"name": "a", "preset": "tiny", "seed": 1},
      {"name": "b", "preset": "tiny", "seed": 2, "override": {"camera": {"views": 6}}}
    ],
    "detectors": ["bbox", "ellipse-unc"],
    "estimators": ["ellipse-plus"],
    "view_ratios": [1, 0.5]
  })");
}

void WriteJson(const fs::path& p, const Json& j) { WriteFileAtomic(p, j.dump(2)); }

// Every result file: relative path -> bytes.
std::map<std::string, std::string> Results(const fs::path& out) {
  std::map<std::string, std::string> r;
  for (const auto& e : fs::recursive_directory_iterator(out / "results")) {
    if (e.is_regular_file()) {
      r[fs::relative(e.path(), out / "results").string()] = ReadFileBytes(e.path());
    }
  }
  return r;
}

// The step ids a sweep's output says it ran.
std::set<std::string> Ran(const std::string& out) {
  std::set<std::string> ran;
  const std::regex line(R"(^ran +(\S+) )");
  std::istringstream in(out);
  for (std::string l; std::getline(in, l);) {
    std::smatch m;
    if (std::regex_search(l, m, line)) ran.insert(m[1]);
  }
  return ran;
}

Json WithoutTiming(const std::string& text) {
  Json j = Json::parse(text);
  j.erase("timing");
  return j;
}

class SweepCli : public ::testing::Test {
 protected:
  TempFolder tmp_{"occ_sweep_test"};
  fs::path config_ = tmp_.path() / "sweep.json";
  fs::path out_ = tmp_.path() / "out";

  RunResult Sweep(const std::string& extra = "") {
    return Occbench("sweep --config " + Quote(config_) + " --out " + Quote(out_) + " --threads 2 " +
                    extra);
  }
};

TEST_F(SweepCli, RerunChangesNoResultAndForceChangesOnlyTiming) {
  WriteJson(config_, TinySweep());
  const RunResult first = Sweep();
  ASSERT_EQ(first.status, 0) << first.out;
  const auto before = Results(out_);
  // 2 datasets x (2 detectors + 2 view settings).
  ASSERT_EQ(before.size(), 8u);
  std::map<std::string, fs::file_time_type> mtimes;
  for (const auto& [f, bytes] : before) mtimes[f] = fs::last_write_time(out_ / "results" / f);

  const RunResult again = Sweep();
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_TRUE(Ran(again.out).empty()) << again.out;
  EXPECT_EQ(Results(out_), before);
  for (const auto& [f, t] : mtimes) {
    EXPECT_EQ(fs::last_write_time(out_ / "results" / f), t) << f << " was rewritten";
  }

  const RunResult forced = Sweep("--force");
  ASSERT_EQ(forced.status, 0) << forced.out;
  EXPECT_EQ(Ran(forced.out).size(), Ran(first.out).size());
  const auto after = Results(out_);
  ASSERT_EQ(after.size(), before.size());
  for (const auto& [f, bytes] : before) {
    EXPECT_EQ(WithoutTiming(after.at(f)), WithoutTiming(bytes)) << f;
  }
}

TEST_F(SweepCli, ChangedInputRerunsExactlyTheAffectedCells) {
  WriteJson(config_, TinySweep());
  ASSERT_EQ(Sweep().status, 0);
  const auto before = Results(out_);

  // Another seed for dataset b: b's steps and cells only.
  Json c = TinySweep();
  c["datasets"][1]["seed"] = 3;
  WriteJson(config_, c);
  const RunResult r = Sweep();
  ASSERT_EQ(r.status, 0) << r.out;
  const std::set<std::string> ran = Ran(r.out);
  EXPECT_EQ(ran.size(), 1u + 2 + 2 + 2 + 2)
      << r.out;  // generate, detect x2, score x2, (estimate, score) x2
  for (const std::string& id : ran) EXPECT_NE(id.find("/b"), std::string::npos) << id;
  const auto after = Results(out_);
  for (const auto& [f, bytes] : before) {
    if (f.rfind("a/", 0) == 0) {
      EXPECT_EQ(after.at(f), bytes) << f;
    } else {
      EXPECT_NE(WithoutTiming(after.at(f))["dataset"], WithoutTiming(bytes)["dataset"]) << f;
    }
  }

  // A new view setting: its estimate and score steps, for both datasets.
  c["view_ratios"] = {1, 0.5, 0.25};
  WriteJson(config_, c);
  const RunResult r2 = Sweep();
  ASSERT_EQ(r2.status, 0) << r2.out;
  EXPECT_EQ(Ran(r2.out),
            (std::set<std::string>{
                "estimate/a/ellipse-plus/ratio-0.25", "score/a/estimate/ellipse-plus/ratio-0.25",
                "estimate/b/ellipse-plus/ratio-0.25", "score/b/estimate/ellipse-plus/ratio-0.25"}));
  EXPECT_EQ(Results(out_).size(), 10u);

  // A changed input file (a detections file edited by hand): the cells that
  // read it rerun from it, and the detect step remakes it.
  const fs::path dets = out_ / "detections" / "a" / "bbox.json";
  std::string text = ReadFileBytes(dets);
  WriteFileAtomic(dets, text + "\n");
  const RunResult r3 = Sweep();
  ASSERT_EQ(r3.status, 0) << r3.out;
  EXPECT_EQ(Ran(r3.out), (std::set<std::string>{"detect/a/bbox"})) << r3.out;
}

TEST_F(SweepCli, ResultNamesTheDatasetAndItsCommandReproducesIt) {
  WriteJson(config_, TinySweep());
  ASSERT_EQ(Sweep().status, 0);
  const fs::path res = out_ / "results" / "a" / "estimate-ellipse-plus-ratio-0.5.json";
  const ResultFile r = ReadResult(res);
  EXPECT_EQ(r.task, "estimation3d");
  EXPECT_EQ(r.method, "ellipse-plus");
  EXPECT_EQ(r.status, "ok");
  EXPECT_EQ(r.dataset, Sha256FileHex(out_ / "data" / "a" / "MANIFEST.sha256"));
  EXPECT_EQ(r.params.at("view_ratio"), 0.5);
  EXPECT_EQ(r.params.at("estimator"), "ellipse-plus");
  EXPECT_EQ(r.params.at("seed"), 1);
  for (const char* k : {"generate_s", "detect_s", "estimate_s", "score_s"}) {
    EXPECT_TRUE(r.timing.contains(k)) << k;
  }
  EXPECT_FALSE(r.occbench_version.empty());
  // The command is the whole chain; run it elsewhere (paths rewritten to a
  // fresh folder) and the score comes out the same.
  const fs::path again = tmp_.path() / "again";
  std::string cmd = r.command;
  for (size_t p = 0; (p = cmd.find(out_.string(), p)) != std::string::npos;) {
    cmd.replace(p, out_.string().size(), again.string());
    p += again.string().size();
  }
  fs::create_directories(again / "detections" / "a");
  fs::create_directories(again / "estimates" / "a");
  fs::create_directories(again / "scores" / "a");
  const std::string bin = fs::path(OCC_BINARY).parent_path().string();
  const RunResult run = Shell("PATH=" + Quote(bin) + ":$PATH; " + cmd);
  ASSERT_EQ(run.status, 0) << cmd << "\n" << run.out;
  const ResultFile mine =
      ReadResult(again / "scores" / "a" / "estimate-ellipse-plus-ratio-0.5.json");
  EXPECT_EQ(mine.dataset, r.dataset);
  EXPECT_EQ(mine.metrics, r.metrics);
}

TEST_F(SweepCli, FailedCellIsRecordedAndTheSweepGoesOn) {
  // A failure that only generating finds (the configs themselves are
  // checked before the sweep starts: BadConfigsExitTwoNamingTheField): a
  // model file that does not exist.
  Json c = TinySweep();
  c["datasets"][1]["override"] = Json::parse(
      R"({"objects": [{"model": "/nonexistent/occbench-model.obj", "size_mm": 110,
                       "count": 1, "role": "target"}]})");
  WriteJson(config_, c);
  const RunResult r = Sweep();
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("FAILED b/detect/bbox"), std::string::npos) << r.out;
  const ResultFile bad = ReadResult(out_ / "results" / "b" / "detect-bbox.json");
  EXPECT_EQ(bad.status, "failed");
  EXPECT_NE(bad.error.find("generate/b exited with status 2"), std::string::npos) << bad.error;
  EXPECT_NE(bad.error.find("no such mesh file"), std::string::npos) << bad.error;
  EXPECT_TRUE(bad.metrics.empty());
  const ResultFile good = ReadResult(out_ / "results" / "a" / "detect-bbox.json");
  EXPECT_EQ(good.status, "ok");
  EXPECT_TRUE(good.metrics.contains("AP_star"));
  // Fixed, the failed cells run and the good ones stay.
  const std::string good_bytes = ReadFileBytes(out_ / "results" / "a" / "detect-bbox.json");
  WriteJson(config_, TinySweep());
  const RunResult fixed = Sweep();
  EXPECT_EQ(fixed.status, 0) << fixed.out;
  EXPECT_EQ(ReadResult(out_ / "results" / "b" / "detect-bbox.json").status, "ok");
  EXPECT_EQ(ReadFileBytes(out_ / "results" / "a" / "detect-bbox.json"), good_bytes);
}

TEST_F(SweepCli, BadConfigsExitTwoNamingTheField) {
  struct Case {
    const char* patch;
    const char* field;
  };
  for (const Case& k :
       {Case{R"({"detectors": ["yolo"]})", "detectors[0]"},
        Case{R"({"view_ratios": [0]})", "view_ratios[0]"},
        Case{R"({"views": ["some"]})", "views[0]"},
        Case{R"({"format": "occbench-sweep/2"})", "format"}, Case{R"({"colour": 1})", "colour"},
        // A width that score --bin-width refuses (more than 1000 bins), not
        // a failed score step per cell.
        Case{R"({"visibility_bin_width": 1e-7})", "visibility_bin_width"},
        // The generator configs of the datasets, checked
        // before the sweep starts (each entry once, its
        // seeds not repeated in the message).
        Case{R"({"datasets": [{"name": "a", "preset": "tiny"},
                                              {"name": "b", "preset": "huge"}]})",
             "datasets[1].preset"},
        Case{R"({"datasets": [{"name": "a", "preset": "tiny", "seeds": [1, 2]},
                                              {"name": "b", "preset": "tiny",
                                               "override": {"image": {"width": -5}}}]})",
             "datasets[1].override.image.width"}}) {
    Json c = TinySweep();
    c.merge_patch(Json::parse(k.patch));
    WriteJson(config_, c);
    const RunResult r = Sweep();
    EXPECT_EQ(r.status, 2) << k.patch << "\n" << r.out;
    EXPECT_NE(r.out.find(k.field), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(config_.string()), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out_)) << "a bad config wrote output";
  }
  const RunResult missing = Occbench("sweep --config nosuch --out " + Quote(out_));
  EXPECT_EQ(missing.status, 2) << missing.out;
  EXPECT_NE(missing.out.find("paper"), std::string::npos) << missing.out;
}

TEST(SweepConfig, BundledConfigsParseAndExpandBinsAndSeeds) {
  for (const BundledSweep& b : BundledSweeps()) {
    const SweepConfig c = LoadSweepConfig(b.name);
    EXPECT_EQ(c.name, b.name);
    const SweepPlan p = PlanSweep(c, "out");
    EXPECT_FALSE(p.cells.empty()) << b.name;
  }
  const SweepConfig paper = LoadSweepConfig("paper");
  // Per dataset: 4 detectors (2D), and 4 estimators x 3 ratios on each of
  // the 2 detectors of estimate_from (3D).
  EXPECT_EQ(PlanSweep(paper, "o").cells.size(), 2u * (4 + 2 * 4 * 3));
  const SweepConfig vis = LoadSweepConfig("visibility");
  ASSERT_EQ(vis.datasets.size(), 4u);
  EXPECT_EQ(vis.datasets[0].name, "duck-vis-v0.1-0.3");
  EXPECT_EQ(vis.datasets[3].visibility->second, 1.0);
  const SweepConfig views = LoadSweepConfig("views");
  ASSERT_EQ(views.views.size(), 8u);
  EXPECT_EQ(views.views.back().id, "all");
  Json j = TinySweep();
  j["datasets"][0].erase("seed");
  j["datasets"][0]["seeds"] = {4, 5};
  const SweepConfig s = ParseSweepConfig(j, "x.json", ".");
  ASSERT_EQ(s.datasets.size(), 3u);
  EXPECT_EQ(s.datasets[0].name, "a-s4");
  EXPECT_EQ(*s.datasets[1].seed, 5u);
  // Every step reads only what earlier steps wrote.
  const SweepPlan plan = PlanSweep(s, "o");
  std::set<std::string> seen;
  for (const std::string& id : plan.order) {
    for (const std::string& dep : plan.steps.at(id).after) EXPECT_TRUE(seen.count(dep)) << id;
    seen.insert(id);
  }
}

}  // namespace
}  // namespace occ::test
