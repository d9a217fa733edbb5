// `occbench score` on detections that carry a category instead of an
// obj_id, as a user runs it: on a tiny dataset whose models are one per
// category (no shape variants) the category score is the obj_id score, and
// malformed files exit 2 naming the file and the field.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "tests/common/cli.h"
#include "tests/common/json_file.h"
#include "tests/common/suite_folder.h"

namespace occ::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class ScoreCategoryCli : public SuiteFolderTest<ScoreCategoryCli> {
 protected:
  static void SetUpTestSuite() {
    MakeSuiteFolder("occ_score_category");
    // tiny without shape variants: duck, cup, fruit and teapot, one obj_id
    // each.
    SaveJson(Path("one.json"), json::parse(R"({"preset": "tiny", "objects": [
           {"model": "duck", "size_mm": 110, "count": 1, "role": "target"},
           {"model": ["cup", "fruit", "teapot"], "size_mm": 100, "count": 3,
            "role": "distractor", "vary_shape": false}]})"));
    const RunResult g =
        Occbench("generate --config " + Quote(Path("one.json")) + " --out " + Quote(Data()));
    ASSERT_EQ(g.status, 0) << g.out;
    const RunResult d = Occbench("detect --data " + Quote(Data()) + " --method maskfit --out " +
                                 Quote(Path("obj.json")));
    ASSERT_EQ(d.status, 0) << d.out;
  }
  static std::string Data() { return Path("data"); }
  // The obj_id detections with each obj_id replaced by its category.
  static json ByCategory() {
    const json info = LoadJson(fs::path(Data()) / "models" / "models_info.json");
    json d = LoadJson(Path("obj.json"));
    for (json& x : d["detections"]) {
      x["category"] = info.at(std::to_string(x["obj_id"].get<int>())).at("category");
      x.erase("obj_id");
    }
    return d;
  }
  static RunResult Score(const std::string& dets, const std::string& out) {
    return Occbench("score --data " + Quote(Data()) + " --detections " + Quote(dets) + " --out " +
                    Quote(out));
  }
};

TEST_F(ScoreCategoryCli, OneModelPerCategoryScoresAsObjIds) {
  const json info = LoadJson(fs::path(Data()) / "models" / "models_info.json");
  std::set<std::string> categories;
  for (const auto& [id, m] : info.items()) categories.insert(m["category"]);
  ASSERT_EQ(categories.size(), info.size());  // one to one
  SaveJson(Path("cat.json"), ByCategory());
  const RunResult a = Score(Path("obj.json"), Path("r_obj.json"));
  ASSERT_EQ(a.status, 0) << a.out;
  const RunResult b = Score(Path("cat.json"), Path("r_cat.json"));
  ASSERT_EQ(b.status, 0) << b.out;
  const json ra = LoadJson(Path("r_obj.json")), rb = LoadJson(Path("r_cat.json"));
  EXPECT_GT(ra["metrics"]["AP_star"].get<double>(), 0);
  EXPECT_EQ(ra["metrics"], rb["metrics"]);
  EXPECT_EQ(ra["breakdowns"], rb["breakdowns"]);
  EXPECT_FALSE(ra["params"].contains("classes_by"));
  EXPECT_EQ(rb["params"]["classes_by"], "category");
}

TEST_F(ScoreCategoryCli, RefusesMalformedCategoryFiles) {
  struct Case {
    std::string what, field;
    json file;
  };
  std::vector<Case> cases;
  json both = LoadJson(Path("obj.json"));
  both["detections"][2]["category"] = "duck";
  cases.push_back({"both", "detections[2].category", both});
  json neither = LoadJson(Path("obj.json"));
  neither["detections"][1].erase("obj_id");
  cases.push_back({"neither", "detections[1].obj_id", neither});
  json unknown = ByCategory();
  unknown["detections"][3]["category"] = "spider";
  cases.push_back({"unknown", "detections[3].category", unknown});
  json mixed = LoadJson(Path("obj.json"));
  mixed["detections"][4]["category"] = "cup";
  mixed["detections"][4].erase("obj_id");
  cases.push_back({"mixed", "detections[4].category", mixed});
  json mixed_other = ByCategory();
  mixed_other["detections"][1]["obj_id"] = 1;
  mixed_other["detections"][1].erase("category");
  cases.push_back({"mixed, category first", "detections[1].obj_id", mixed_other});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string path = Path("bad.json"), out = Path("r_bad.json");
    SaveJson(path, c.file);
    const RunResult r = Score(path, out);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(path), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("'" + c.field + "'"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
}  // namespace occ::test
