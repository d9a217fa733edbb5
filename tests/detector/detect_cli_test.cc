// detect, score and train-detector as a user runs them, on the tiny preset:
// determinism over thread counts, the oracle's exact GT at noise 0, outside
// masks, result files, and exit status 2 naming the entry and the field for
// broken detections files.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>

#include "dataset/atomic_io.h"
#include "dataset/detections_file.h"
#include "dataset/json_util.h"
#include "dataset/layout.h"
#include "dataset/scene_io.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"
#include "tests/common/tiny_dataset.h"

namespace occ::test {
namespace {

namespace fs = std::filesystem;

// The shared tiny dataset (tests/common/tiny_dataset.h); the outputs in a
// folder of the suite's own.
class DetectCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { root_ = new TempFolder("occ_detect_test"); }
  static void TearDownTestSuite() { delete root_; }
  static std::string Data() { return TinyDataset().string(); }
  static std::string Path(const std::string& name) { return (root_->path() / name).string(); }
  static RunResult Detect(const std::string& method, const std::string& out,
                          const std::string& extra = "") {
    return Occbench("detect --data " + Quote(Data()) + " --method " + method + " --out " +
                    Quote(Path(out)) + " " + extra);
  }
  static TempFolder* root_;
};

TempFolder* DetectCli::root_ = nullptr;

TEST_F(DetectCli, EveryMethodIsDeterministicOverThreads) {
  for (const char* m : {"bbox", "maskfit", "ellipse-unc", "oracle-noise"}) {
    SCOPED_TRACE(m);
    const RunResult a = Detect(m, std::string(m) + "_1.json", "--threads 1");
    ASSERT_EQ(a.status, 0) << a.out;
    ASSERT_EQ(Detect(m, std::string(m) + "_2.json", "--threads 2").status, 0);
    const std::string t1 = ReadFileBytes(Path(std::string(m) + "_1.json"));
    EXPECT_EQ(t1, ReadFileBytes(Path(std::string(m) + "_2.json")));
    const DetectionsFile f = DecodeDetections(t1, m);
    EXPECT_EQ(f.method, m);
    EXPECT_GT(f.detections.size(), 10u);
    for (const Detection& d : f.detections) {
      EXPECT_TRUE(d.inst_id && d.ellipse && d.q && d.offsets);
    }
  }
}

// bbox and maskfit scored every detection 1, so COCO's ranking (ties keep
// file order) made their AP depend on the order of the file: the same
// detections reversed scored otherwise. Their scores now rank.
TEST_F(DetectCli, BboxAndMaskfitScoresRankSoTheFileOrderDoesNotMatter) {
  for (const std::string m : {"bbox", "maskfit"}) {
    SCOPED_TRACE(m);
    ASSERT_EQ(Detect(m, m + "_fwd.json").status, 0);
    Json j = LoadJsonFile(Path(m + "_fwd.json"));
    EXPECT_TRUE(j["params"].contains("score")) << "the score's definition";
    std::set<double> scores;
    for (const Json& d : j["detections"]) scores.insert(d["score"].get<double>());
    EXPECT_GT(scores.size(), j["detections"].size() / 2) << "few ties";
    for (double x : scores) {
      EXPECT_GT(x, 0);
      EXPECT_LT(x, 1);
    }
    std::reverse(j["detections"].begin(), j["detections"].end());
    WriteFile(Path(m + "_rev.json"), j.dump());
    Json metrics[2];
    for (int k = 0; k < 2; ++k) {
      const std::string in = Path(m + (k ? "_rev.json" : "_fwd.json"));
      const std::string out = Path(m + (k ? "_rev_r.json" : "_fwd_r.json"));
      const RunResult r = Occbench("score --data " + Quote(Data()) + " --detections " + Quote(in) +
                                   " --out " + Quote(out));
      ASSERT_EQ(r.status, 0) << r.out;
      metrics[k] = LoadJsonFile(out)["metrics"];
    }
    for (const char* key : {"AP_star", "AP80", "MR_star", "MR80", "APtheta_star"})
      EXPECT_EQ(metrics[0][key], metrics[1][key]) << key;
  }
}

TEST_F(DetectCli, OracleAtNoiseZeroIsTheGtAndScoresPerfectly) {
  ASSERT_EQ(Detect("oracle-noise", "oracle0.json", "--noise 0").status, 0);
  const DetectionsFile f = ReadDetections(Path("oracle0.json"));
  const SceneAnnotations s = ReadSceneAnnotations(fs::path(Data()) / "test" / "000000");
  size_t k = 0;
  for (const auto& [im, ells] : s.gt_ellipse) {
    for (size_t g = 0; g < ells.size(); ++g) {
      if (!ells[g].ellipse || s.gt_info.at(im)[g].px_count_visib == 0) continue;
      ASSERT_LT(k, f.detections.size());
      const Detection& d = f.detections[k++];
      EXPECT_EQ(d.im_id, im);
      EXPECT_EQ(*d.inst_id, ells[g].inst_id);
      EXPECT_EQ(d.ellipse->cx, ells[g].ellipse->cx);
      EXPECT_EQ(d.ellipse->a, ells[g].ellipse->a);
      EXPECT_EQ(d.ellipse->theta, ells[g].ellipse->theta);
    }
  }
  EXPECT_EQ(k, f.detections.size());
  const RunResult r =
      Occbench("score --data " + Quote(Data()) + " --detections " + Quote(Path("oracle0.json")) +
               " --by visibility --out " + Quote(Path("oracle0_result.json")));
  ASSERT_EQ(r.status, 0) << r.out;
  const Json j = LoadJsonFile(Path("oracle0_result.json"));
  EXPECT_EQ(j["format"], "occbench-result/1");
  EXPECT_EQ(j["task"], "detection2d");
  EXPECT_DOUBLE_EQ(j["metrics"]["AP_star"].get<double>(), 100);
  EXPECT_DOUBLE_EQ(j["metrics"]["APtheta_star"].get<double>(), 100);
  EXPECT_LT(j["metrics"]["MR_star"].get<double>(), 1e-6);
  EXPECT_EQ(j["breakdowns"]["visibility"].size(), 10u);
  EXPECT_NE(j["command"].get<std::string>().find("--by visibility"), std::string::npos);
}

TEST_F(DetectCli, OutsideMasksInTheSameNaming) {
  const fs::path masks = root_->path() / "masks";
  const fs::path dst = masks / "test" / "000000" / "mask_visib";
  fs::create_directories(dst);
  // Only image 0's masks.
  for (int g = 0; g < 4; ++g) {
    fs::copy_file(MaskVisibPath(fs::path(Data()) / "test" / "000000", 0, g),
                  MaskVisibPath(masks / "test" / "000000", 0, g));
  }
  const RunResult r = Detect("maskfit", "outside.json", "--masks " + Quote(masks.string()));
  ASSERT_EQ(r.status, 0) << r.out;
  const DetectionsFile f = ReadDetections(Path("outside.json"));
  ASSERT_FALSE(f.detections.empty());
  for (const Detection& d : f.detections) EXPECT_EQ(d.im_id, 0);
  ASSERT_EQ(Detect("maskfit", "own.json").status, 0);
  const DetectionsFile own = ReadDetections(Path("own.json"));
  for (size_t i = 0; i < f.detections.size(); ++i) {
    EXPECT_EQ(f.detections[i].ellipse->a, own.detections[i].ellipse->a);
  }
}

TEST_F(DetectCli, BrokenDetectionsFilesExitTwoNamingEntryAndField) {
  ASSERT_EQ(Detect("bbox", "good.json").status, 0);
  const std::string good = ReadFileBytes(Path("good.json"));
  struct Case {
    std::string from, to, expect;
  };
  // Each edit hits entry 1 (the second line of entries) or the header.
  const size_t second = good.find("\n    {", good.find("\n    {") + 1);
  ASSERT_NE(second, std::string::npos);
  auto edit_entry = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const size_t at = t.find(from, second);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  std::vector<std::pair<std::string, std::string>> cases = {
      {std::string(good).replace(good.find("occbench-detections/1"), 21, "occbench-detections/0"),
       "format"},
      {std::string(good).replace(good.find("\"dataset\": \"") + 12, 4, "ffff"), "dataset"},
      {edit_entry("\"im_id\":", "\"im_id\":9"), "detections[1].im_id"},
      {edit_entry("\"ellipse\":[", "\"ellipse\":[NaN,"), "detections[1]"},
      {edit_entry("\"score\":", "\"scor\":"), "detections[1].scor"},
      {edit_entry("\"bbox\"", "\"box\""), "detections[1].b"},
  };
  // Negative axis: rewrite entry 1's ellipse.
  {
    std::string t = good;
    const size_t at = t.find("\"ellipse\":[", second) + 11;
    size_t c = at;
    for (int k = 0; k < 2; ++k) c = t.find(',', c) + 1;
    t.insert(c, "-");
    cases.push_back({t, "detections[1].ellipse"});
  }
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].second);
    const std::string file = Path("bad" + std::to_string(i) + ".json");
    WriteFileAtomic(file, cases[i].first);
    const RunResult r = Occbench("score --data " + Quote(Data()) + " --detections " + Quote(file) +
                                 " --out " + Quote(Path("bad_result.json")));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(cases[i].second), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(file), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(Path("bad_result.json")));
}

TEST_F(DetectCli, TrainDetectorWritesAModelThatDetectUses) {
  const RunResult t =
      Occbench("train-detector --data " + Quote(Data()) + " --out " + Quote(Path("model.json")));
  ASSERT_EQ(t.status, 0) << t.out;
  // Training is deterministic, whatever the thread count.
  const RunResult t1 = Occbench("train-detector --threads 1 --data " + Quote(Data()) + " --out " +
                                Quote(Path("model1.json")));
  ASSERT_EQ(t1.status, 0) << t1.out;
  Json m2 = LoadJsonFile(Path("model.json"));
  Json m1 = LoadJsonFile(Path("model1.json"));
  m2["training"].erase("command");  // names its own --out
  m1["training"].erase("command");
  EXPECT_EQ(m1.dump(), m2.dump());
  const RunResult d = Detect("ellipse-unc", "unc.json", "--model " + Quote(Path("model.json")));
  ASSERT_EQ(d.status, 0) << d.out;
  const DetectionsFile f = ReadDetections(Path("unc.json"));
  for (const Detection& x : f.detections) {
    ASSERT_TRUE(x.sigma && x.sigma_obs);
    for (double s : *x.sigma) EXPECT_GT(s, 0);
  }
  EXPECT_EQ(Detect("bbox", "x.json", "--model " + Quote(Path("model.json"))).status, 2);
  EXPECT_EQ(Detect("nonsense", "x.json").status, 2);
}

}  // namespace
}  // namespace occ::test
