// generate's options that change the config (--seed, --visibility;
// generator/config.h ApplyOverrides): checked with the config they change,
// named as themselves in errors, and giving the bytes of the fields they
// set.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"

namespace occ::test {
namespace {

namespace fs = std::filesystem;

// A small valid config (a duck and two cups, 96x72, 4 views) with `extra`
// appended to its fields.
std::string TinyWith(const std::string& extra) {
  return R"({"name": "t", "scenes": 1, "seed": 3,
    "image": {"width": 96, "height": 72, "hfov_deg": 60, "rgb_samples": 1},
    "objects": [{"model": "duck", "size_mm": 110},
                {"model": "cup", "size_mm": 90, "count": 2, "role": "distractor"}],
    "layout": {"kind": "table", "radius_mm": 160},
    "camera": {"trajectory": "orbit", "views": 4, "radius_mm": 450, "elevation_deg": 30})" +
         extra + "}";
}

// Options that change the config are checked with it and named in errors:
// a bad --visibility is reported as --visibility (with the field it sets),
// not as the preset's or the file's field, whether the config check refuses
// it or the planner cannot meet it.
TEST(Generate, BadVisibilityOptionIsNamedAsTheOption) {
  const TempFolder tmp("occ_generate_cli");
  const fs::path out = tmp.path() / "out";
  for (const char* bad : {"0.9:0.1", "0:1.5", "nan:1", "abc", "0.5"}) {
    SCOPED_TRACE(bad);
    const RunResult r = Occbench("generate --preset duck --visibility " + std::string(bad) +
                                 " --out " + out.string());
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("field '--visibility'"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(std::string("'") + bad + "'"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("preset:duck"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
  }
  // Out of [0, 1]: the config's own check of visibility.range, named as
  // the option that set it.
  const RunResult range =
      Occbench("generate --preset duck --visibility 0:1.5 --out " + out.string());
  EXPECT_NE(range.out.find("(visibility.range)"), std::string::npos) << range.out;
  // A range the planner cannot meet: the planner's error, named as the
  // option (the config file's own range was met before).
  const fs::path cfg = tmp.path() / "occ_vis.json";
  std::ofstream(cfg) << TinyWith(R"(, "visibility": {"mode": "sequence",
      "range": [0, 1], "max_layouts": 2, "candidates_factor": 2})");
  ASSERT_EQ(Occbench("generate --config " + cfg.string() + " --out " + out.string()).status, 0);
  fs::remove_all(out);
  const RunResult r =
      Occbench("generate --config " + cfg.string() + " --visibility 0:0.001 --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("field '--visibility': '0:0.001' (visibility.range): scene 0"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find(cfg.string()), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  // The same range from the file names the file and its field.
  std::ofstream(cfg) << TinyWith(R"(, "visibility": {"mode": "sequence",
      "range": [0, 0.001], "max_layouts": 2, "candidates_factor": 2})");
  const RunResult f = Occbench("generate --config " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(f.status, 2) << f.out;
  EXPECT_NE(f.out.find(cfg.string() + ": field 'visibility.range'"), std::string::npos) << f.out;
}

// --seed and --visibility set exactly what the config's own fields would:
// the preset's seed given again changes no byte, and a --visibility range is
// the dataset's visibility.range (mode sequence for a preset without one).
TEST(Generate, OverridesGiveTheBytesOfTheFieldsTheySet) {
  const TempFolder tmp("occ_generate_cli");
  const fs::path a = tmp.path() / "a", b = tmp.path() / "b";
  ASSERT_EQ(Occbench("generate --preset tiny --out " + a.string()).status, 0);
  ASSERT_EQ(Occbench("generate --preset tiny --seed 1 --out " + b.string()).status, 0);
  EXPECT_EQ(ReadText(a / "MANIFEST.sha256"), ReadText(b / "MANIFEST.sha256"));
  const fs::path c = tmp.path() / "c";
  ASSERT_EQ(Occbench("generate --preset tiny --visibility 0.25:1 --out " + c.string()).status, 0);
  const nlohmann::json info = nlohmann::json::parse(ReadText(c / "dataset.json"));
  EXPECT_EQ(info.at("config").at("visibility").at("range"), nlohmann::json::parse("[0.25, 1.0]"));
  EXPECT_EQ(info.at("config").at("visibility").at("mode"), "sequence");
}

}  // namespace
}  // namespace occ::test
