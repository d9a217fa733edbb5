// estimate without inst_id, as a user runs it: refused unless an
// association is chosen; with --associate gt on the tiny dataset, maskfit
// detections of the instances at least half visible, stripped of their
// inst_id, give the estimates that their inst_ids give. (Not all maskfit
// detections: on tiny, 4 of the 32 are of instances 4 % to 27 % visible,
// whose maskfit ellipse, the MVEE of the visible part, overlaps the GT
// ellipse of the whole object at IoU 0.14 to 0.499 < 0.5: oracle
// association drops them, so those estimates use fewer views.)
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tests/common/cli.h"
#include "tests/common/json_file.h"
#include "tests/common/suite_folder.h"
#include "tests/common/tiny_dataset.h"

namespace occ::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The shared tiny dataset (tests/common/tiny_dataset.h) and its detections.
class AssociateCli : public SuiteFolderTest<AssociateCli> {
 protected:
  static void SetUpTestSuite() {
    MakeSuiteFolder("occ_associate_cli");
    const RunResult d = Occbench("detect --data " + Quote(Data()) + " --method maskfit --out " +
                                 Quote(Path("mf.json")));
    ASSERT_EQ(d.status, 0) << d.out;
    const RunResult o =
        Occbench("detect --data " + Quote(Data()) + " --method oracle-noise --noise 0 --out " +
                 Quote(Path("or.json")));
    ASSERT_EQ(o.status, 0) << o.out;
    // The maskfit detections of GTs with visib_fract >= 0.5.
    const json gt_ell = LoadJson(fs::path(Data()) / "test" / "000000" / "scene_gt_ellipse.json");
    const json all = LoadJson(Path("mf.json"));
    json visible = all;
    visible["detections"] = json::array();
    for (const json& x : all["detections"]) {
      for (const json& g : gt_ell[std::to_string(x["im_id"].get<int>())]) {
        if (g["inst_id"] == x["inst_id"] && g["visib_fract"] >= 0.5) {
          visible["detections"].push_back(x);
        }
      }
    }
    SaveJson(Path("mfv.json"), visible);
    for (const char* f : {"mf", "mfv", "or"}) {
      json stripped = LoadJson(Path(std::string(f) + ".json"));
      for (json& x : stripped["detections"]) x.erase("inst_id");
      SaveJson(Path(std::string(f) + "_noinst.json"), stripped);
    }
  }
  static std::string Data() { return TinyDataset().string(); }
  static RunResult Estimate(const std::string& dets, const std::string& method,
                            const std::string& out, const std::string& extra = "") {
    return Occbench("estimate --data " + Quote(Data()) + " --detections " + Quote(dets) +
                    " --method " + method + " --out " + Quote(out) + extra);
  }
};

TEST_F(AssociateCli, DetectionsWithoutInstIdAreRefusedWithoutAnAssociation) {
  const RunResult r = Estimate(Path("mf_noinst.json"), "ellipse-plus", Path("refused.json"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(Path("mf_noinst.json")), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'detections[0].inst_id'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--associate gt"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(Path("refused.json")));
}

TEST_F(AssociateCli, OracleAssociationGivesTheInstIdEstimates) {
  const size_t n = LoadJson(Path("mfv.json"))["detections"].size();
  ASSERT_GE(n, 16u);  // most of the 32
  for (const char* m : {"bbox-plus", "ellipse-plus"}) {
    SCOPED_TRACE(m);
    const std::string by_id = Path(std::string("id_") + m + ".json");
    const std::string by_gt = Path(std::string("gt_") + m + ".json");
    const RunResult a = Estimate(Path("mfv.json"), m, by_id);
    ASSERT_EQ(a.status, 0) << a.out;
    const RunResult b = Estimate(Path("mfv_noinst.json"), m, by_gt, " --associate gt");
    ASSERT_EQ(b.status, 0) << b.out;
    EXPECT_NE(b.out.find(std::to_string(n) + " detections matched to GT instances, 0 unmatched"),
              std::string::npos)
        << b.out;
    const json ea = LoadJson(by_id), eb = LoadJson(by_gt);
    EXPECT_FALSE(ea["estimates"].empty());
    EXPECT_EQ(ea["estimates"], eb["estimates"]);
    EXPECT_EQ(ea["failed"], eb["failed"]);
    EXPECT_EQ(eb["params"]["associate"], "gt");
    EXPECT_EQ(eb["params"]["associate_min_iou"], 0.5);
    EXPECT_EQ(eb["params"]["associated_detections"], n);
    EXPECT_EQ(eb["params"]["unmatched_detections"], 0);
    EXPECT_FALSE(ea["params"].contains("associate"));
  }
}

TEST_F(AssociateCli, EveryMaskfitDetectionIsMatchedOrCounted) {
  const size_t n = LoadJson(Path("mf.json"))["detections"].size();
  const RunResult r =
      Estimate(Path("mf_noinst.json"), "ellipse-plus", Path("all.json"), " --associate gt");
  ASSERT_EQ(r.status, 0) << r.out;
  const json p = LoadJson(Path("all.json"))["params"];
  EXPECT_EQ(p["associated_detections"].get<size_t>() + p["unmatched_detections"].get<size_t>(), n);
  EXPECT_GT(p["associated_detections"].get<size_t>(), n / 2);
}

TEST_F(AssociateCli, AssociateGtIgnoresTheFilesInstIds) {
  // The same association with or without the file's inst_ids.
  const RunResult a =
      Estimate(Path("mf.json"), "ellipse-plus", Path("with.json"), " --associate gt");
  ASSERT_EQ(a.status, 0) << a.out;
  const RunResult b =
      Estimate(Path("mf_noinst.json"), "ellipse-plus", Path("without.json"), " --associate gt");
  ASSERT_EQ(b.status, 0) << b.out;
  const json ea = LoadJson(Path("with.json")), eb = LoadJson(Path("without.json"));
  EXPECT_EQ(ea["estimates"], eb["estimates"]);
  EXPECT_EQ(ea["params"]["ignored_inst_ids"], LoadJson(Path("mf.json"))["detections"].size());
  EXPECT_EQ(eb["params"]["ignored_inst_ids"], 0);
  const RunResult u =
      Estimate(Path("mf_noinst.json"), "ellipse-plus", Path("x.json"), " --associate nearest");
  EXPECT_EQ(u.status, 2) << u.out;
  EXPECT_NE(u.out.find("--associate"), std::string::npos) << u.out;
}

TEST_F(AssociateCli, EstimateSweepTakesTheAssociation) {
  // Exact oracle detections (sigmas for e-var and evar-kl), no inst_id.
  const std::string base =
      "estimate-sweep --data " + Quote(Data()) + " --detections " + Quote(Path("or_noinst.json"));
  const RunResult refused = Occbench(base);
  EXPECT_EQ(refused.status, 2) << refused.out;
  const RunResult r = Occbench(base + " --associate gt --out " + Quote(Path("sweep")));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("Average O3D"), std::string::npos) << r.out;
  // Named after the dataset's folder, tiny.
  const json e = LoadJson(fs::path(Path("sweep")) / "tiny_evar-kl_1.json");
  EXPECT_EQ(e["params"]["associate"], "gt");
}

}  // namespace
}  // namespace occ::test
