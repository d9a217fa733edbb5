// occbench estimate, estimate-sweep and score --estimates as a user runs
// them, on the tiny preset with exact oracle detections (noise 0): the truth
// is the dataset's own scene_gt_ellipsoid.json. Bad inputs exit 2 naming
// the entry.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"
#include "tests/common/tiny_dataset.h"

namespace occ::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json Load(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

void Save(const fs::path& p, const json& j) { std::ofstream(p) << j.dump(); }

// The shared tiny dataset (tests/common/tiny_dataset.h) and its exact
// detections for the whole suite.
class EstimateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempFolder("occ_estimate_cli");
    const RunResult d = Occbench("detect --data " + Quote(Data()) +
                                 " --method oracle-noise --noise 0 --out " + Path("det.json"));
    ASSERT_EQ(d.status, 0) << d.out;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Data() { return TinyDataset().string(); }
  static std::string Path(const std::string& name) { return (dir_->path() / name).string(); }
  static TempFolder* dir_;
};

TempFolder* EstimateCli::dir_ = nullptr;

TEST_F(EstimateCli, ExactDetectionsGiveTheGtEllipsoids) {
  for (const char* m : {"ellipse-plus", "e-var", "evar-kl"}) {
    SCOPED_TRACE(m);
    const std::string est = Path(std::string(m) + ".json");
    const RunResult e = Occbench("estimate --data " + Quote(Data()) + " --detections " +
                                 Path("det.json") + " --method " + m + " --out " + est);
    ASSERT_EQ(e.status, 0) << e.out;
    const RunResult s = Occbench("score --data " + Quote(Data()) + " --estimates " + est +
                                 " --out " + Path("r.json"));
    ASSERT_EQ(s.status, 0) << s.out;
    const json r = Load(Path("r.json"));
    EXPECT_EQ(r["task"], "estimation3d");
    EXPECT_GT(r["metrics"]["estimable"].get<int>(), 0);
    EXPECT_EQ(r["metrics"]["failed"], 0);
    // Every estimable instance, not only the mean, and independently of the
    // scorer: centres against scene_gt_ellipsoid.json.
    for (const json& i : r["extra"]["per_instance"]) {
      if (i["estimable"]) {
        EXPECT_GE(i["O3D"].get<double>(), 99.5) << i.dump();
      }
    }
    const json gt = Load(fs::path(Data()) / "test" / "000000" / "scene_gt_ellipsoid.json");
    // Held by name: a range-for over Load(est)["estimates"] iterates a member
    // of a temporary destroyed before the loop (heap-use-after-free, ASan).
    const json estimates = Load(est);
    for (const json& x : estimates["estimates"]) {
      const json& g = gt[x["inst_id"].get<int>()];
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(x["center"][k].get<double>(), g["center"][k].get<double>(), 0.05);
        EXPECT_NEAR(x["axes"][k].get<double>(), g["axes"][k].get<double>(), 0.05);
      }
    }
  }
}

TEST_F(EstimateCli, ViewSelectionIsRecordedAndShared) {
  for (const char* m : {"bbox-plus", "evar-kl"}) {
    const RunResult e = Occbench("estimate --data " + Quote(Data()) + " --detections " +
                                 Path("det.json") + " --method " + m + " --view-ratio 0.5 --out " +
                                 Path(std::string("half_") + m + ".json"));
    ASSERT_EQ(e.status, 0) << e.out;
  }
  const json a = Load(Path("half_bbox-plus.json"));
  const json b = Load(Path("half_evar-kl.json"));
  EXPECT_EQ(a["views"], b["views"]);
  // 8 views, ratio 1/2: every second one.
  EXPECT_EQ(a["views"][0]["im_ids"], json::array({0, 2, 4, 6}));
  for (const json& x : b["estimates"]) {
    EXPECT_LE(x["views_used"].size(), 4u);
  }
}

TEST_F(EstimateCli, BadInputExitsTwoNamingTheEntry) {
  const std::string base =
      "estimate --data " + Quote(Data()) + " --out " + Path("bad_out.json") + " --detections ";
  // Usage.
  EXPECT_EQ(Occbench(base + Path("det.json") + " --method evar").status, 2);
  EXPECT_EQ(Occbench(base + Path("det.json") + " --method e-var --views 3 --view-ratio 0.5").status,
            2);
  EXPECT_EQ(Occbench(base + Path("det.json") + " --method e-var --view-ratio 1.5").status, 2);
  // A detection of an instance the image does not show.
  json d = Load(Path("det.json"));
  d["detections"][3]["inst_id"] = 77;
  Save(Path("bad_det.json"), d);
  RunResult r = Occbench(base + Path("bad_det.json") + " --method e-var");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("detections[3].inst_id"), std::string::npos) << r.out;
  // e-var needs sigmas.
  d = Load(Path("det.json"));
  d["detections"][5].erase("sigma");
  Save(Path("bad_det.json"), d);
  r = Occbench(base + Path("bad_det.json") + " --method e-var");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("detections[5].sigma"), std::string::npos) << r.out;
  // Estimates that do not match the dataset.
  ASSERT_EQ(Occbench(base + Path("det.json") + " --method ellipse-plus").status, 0);
  json e = Load(Path("bad_out.json"));
  e["estimates"][1]["obj_id"] = 999;
  Save(Path("bad_est.json"), e);
  r = Occbench("score --data " + Quote(Data()) + " --estimates " + Path("bad_est.json") +
               " --out " + Path("r2.json"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("estimates[1].obj_id"), std::string::npos) << r.out;
  e = Load(Path("bad_out.json"));
  e["dataset"] = std::string(64, '0');
  Save(Path("bad_est.json"), e);
  r = Occbench("score --data " + Quote(Data()) + " --estimates " + Path("bad_est.json") +
               " --out " + Path("r2.json"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("dataset"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(Path("r2.json")));
}

TEST_F(EstimateCli, SweepPrintsBothTables) {
  const RunResult r = Occbench("estimate-sweep --data " + Quote(Data()) + " --detections " +
                               Path("det.json") + " --views 5 --out " + Path("sweep"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("Average O3D"), std::string::npos);
  EXPECT_NE(r.out.find("axis-angle"), std::string::npos);
  EXPECT_NE(r.out.find("| evar-kl |"), std::string::npos);
  EXPECT_NE(r.out.find("K=5"), std::string::npos);
  EXPECT_TRUE(fs::exists(fs::path(Path("sweep")) / "tables3d.md"));
}

}  // namespace
}  // namespace occ::test
