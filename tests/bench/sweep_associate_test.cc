// A sweep config's "associate" option reaches every estimate step as
// `--associate gt` and the 3D cells' parameters; other values are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "bench/sweep.h"
#include "dataset/json_util.h"
#include "geometry/error.h"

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
      EXPECT_EQ(std::count(step.argv.begin(), step.argv.end(), "--associate"),
                0)
          << id;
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
  const SweepPlan plan =
      PlanSweep(ParseSweepConfig(Config(), "s.json", "."), "o");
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

}  // namespace
}  // namespace occ
