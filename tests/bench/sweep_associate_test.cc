// A sweep config's "associate" option reaches every estimate step as
// `--associate gt` and the 3D cells' parameters; other values are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "bench/sweep.h"
#include "dataset/json_util.h"
#include "util/error.h"

namespace occ {
namespace {

Json Config() {
  return Json::parse(R"({
    "format": "occbench-sweep/1", "name": "assoc",
    "datasets": [{"name": "t", "preset": "tiny"}],
    "detectors": ["maskfit"], "estimators": ["bbox-plus", "ellipse-plus"],
    "estimate_from": "maskfit", "view_ratios": [1, 0.5]})");
}

bool HasAssociateGt(const std::vector<std::string>& argv) {
  auto it = std::find(argv.begin(), argv.end(), "--associate");
  return it != argv.end() && it + 1 != argv.end() && *(it + 1) == "gt";
}

TEST(SweepAssociate, EstimateStepsPassAssociateGt) {
  Json j = Config();
  j["associate"] = "gt";
  const SweepPlan plan = PlanSweep(ParseSweepConfig(j, "s.json", "."), "o");
  int estimates = 0;
  for (const auto& [id, step] : plan.steps) {
    if (step.kind == "estimate") {
      ++estimates;
      EXPECT_TRUE(HasAssociateGt(step.argv)) << id;
    } else {
      EXPECT_EQ(std::count(step.argv.begin(), step.argv.end(), "--associate"), 0) << id;
    }
  }
  EXPECT_EQ(estimates, 4);
  for (const SweepCell& c : plan.cells) {
    if (c.task == "estimation3d") {
      EXPECT_EQ(c.params["associate"], "gt");
    }
  }
}

TEST(SweepAssociate, AbsentMeansByInstIdAndOtherValuesAreRefused) {
  const SweepPlan plan = PlanSweep(ParseSweepConfig(Config(), "s.json", "."), "o");
  for (const auto& [id, step] : plan.steps) {
    EXPECT_FALSE(HasAssociateGt(step.argv)) << id;
  }
  for (const SweepCell& c : plan.cells) {
    EXPECT_FALSE(c.params.contains("associate"));
  }
  Json j = Config();
  j["associate"] = "hungarian";
  try {
    ParseSweepConfig(j, "s.json", ".");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), "s.json");
    EXPECT_EQ(e.field(), "associate");
  }
}

TEST(SweepAssociate, EstimateFromSeveralDetectorsAndEllipseCnnAssociatesByGt) {
  // The first detector keeps a one-detector sweep's step ids and paths; the
  // second's carry its name; ellipse-cnn (no inst_id) always gets
  // --associate gt, maskfit (inst_ids) does not.
  Json j = Config();
  j["detectors"] = {"maskfit", "ellipse-cnn"};
  j["estimate_from"] = {"maskfit", "ellipse-cnn"};
  const SweepPlan plan = PlanSweep(ParseSweepConfig(j, "s.json", "."), "o");
  const SweepPlan one = PlanSweep(ParseSweepConfig(Config(), "s.json", "."), "o");
  for (const auto& [id, step] : one.steps) {
    ASSERT_TRUE(plan.steps.count(id)) << id;
    EXPECT_EQ(plan.steps.at(id).argv, step.argv) << id;
  }
  int cnn = 0;
  for (const auto& [id, step] : plan.steps) {
    if (step.kind != "estimate") continue;
    const bool from_cnn = id.find("/ellipse-cnn/") != std::string::npos;
    cnn += from_cnn;
    EXPECT_EQ(HasAssociateGt(step.argv), from_cnn) << id;
    EXPECT_NE(
        std::find(step.argv.begin(), step.argv.end(),
                  (from_cnn ? "o/detections/t/ellipse-cnn.json" : "o/detections/t/maskfit.json")),
        step.argv.end())
        << id;
  }
  EXPECT_EQ(cnn, 4);
  int cells3d = 0;
  for (const SweepCell& c : plan.cells) {
    if (c.task != "estimation3d") continue;
    ++cells3d;
    const bool from_cnn = c.params["detector"] == "ellipse-cnn";
    EXPECT_EQ(c.params.contains("associate"), from_cnn) << c.id;
    EXPECT_EQ(c.result.filename().string().rfind("estimate-ellipse-cnn-", 0) == 0, from_cnn)
        << c.id;
  }
  EXPECT_EQ(cells3d, 8);
  Json bad = Config();
  bad["estimate_from"] = Json::array();
  EXPECT_THROW(ParseSweepConfig(bad, "s.json", "."), Error);
  bad["estimate_from"] = {"maskfit", "maskfit"};
  EXPECT_THROW(ParseSweepConfig(bad, "s.json", "."), Error);
}

}  // namespace
}  // namespace occ
