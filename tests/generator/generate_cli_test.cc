// `occbench generate` as a user runs it: determinism across thread counts,
// and bad configs exiting 2 with the file and field named and no output left.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "dataset/png_io.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"

namespace occ::test {
namespace {

namespace fs = std::filesystem;

TEST(Generate, SameManifestWithOneAndTwoThreads) {
  const TempFolder tmp("occ_generate_cli");
  const fs::path a = tmp.path() / "occ_det_1", b = tmp.path() / "occ_det_2";
  ASSERT_EQ(Occbench("generate --preset tiny --threads 1 --out " + a.string()).status, 0);
  ASSERT_EQ(Occbench("generate --preset tiny --threads 2 --out " + b.string()).status, 0);
  const std::string ma = ReadText(a / "MANIFEST.sha256");
  EXPECT_FALSE(ma.empty());
  EXPECT_EQ(ma, ReadText(b / "MANIFEST.sha256"));
  // Another seed gives another dataset.
  const fs::path c = tmp.path() / "occ_det_3";
  ASSERT_EQ(Occbench("generate --preset tiny --seed 7 --out " + c.string()).status, 0);
  EXPECT_NE(ma, ReadText(c / "MANIFEST.sha256"));
  // An existing output is refused without --force, replaced with it.
  const RunResult again = Occbench("generate --preset tiny --out " + a.string());
  EXPECT_EQ(again.status, 2) << again.out;
  EXPECT_EQ(Occbench("generate --preset tiny --force --out " + a.string()).status, 0);
  EXPECT_EQ(ReadText(a / "MANIFEST.sha256"), ma);
  for (const auto& p : {a, b, c}) fs::remove_all(p);
}

// A valid config (the tiny preset's) with one field changed.
std::string TinyWith(const std::string& objects, const std::string& extra = "") {
  return R"({"name": "t", "scenes": 1, "seed": 3,
    "image": {"width": 96, "height": 72, "hfov_deg": 60, "rgb_samples": 1},
    "objects": )" +
         objects + R"(,
    "layout": {"kind": "table", "radius_mm": 160},
    "camera": {"trajectory": "orbit", "views": 4, "radius_mm": 450, "elevation_deg": 30})" +
         extra + "}";
}

const char* kGoodObjects =
    R"([{"model": "duck", "size_mm": 110}, {"model": "cup", "size_mm": 90, "count": 2, "role": "distractor"}])";

struct BadCase {
  const char* name;
  std::string config;
  const char* field;  // must appear in the message
};

TEST(Generate, BadConfigsExitTwoNamingFileAndFieldAndLeaveNothing) {
  const TempFolder tmp("occ_generate_cli");
  const std::string models = OCC_MODELS_DIR;
  const std::vector<BadCase> cases = {
      {"unknown_key", TinyWith(kGoodObjects, R"(, "colour": 3)"), "colour"},
      {"unknown_nested_key",
       TinyWith(kGoodObjects, R"(, "visibility": {"mode": "none", "rnage": [0, 1]})"),
       "visibility.rnage"},
      {"wrong_type", TinyWith(R"([{"model": "duck", "size_mm": "big"}])"), "objects[0].size_mm"},
      {"missing_mesh", TinyWith(R"([{"model": "/no/such/mesh.obj", "size_mm": 50}])"),
       "objects[0].model"},
      {"rejected_mesh",
       TinyWith(R"([{"model": ")" + models +
                R"(/glTF2/MissingBin/BoxTextured.gltf", "size_mm": 50}])"),
       "objects[0].model"},
      {"camera_inside", R"({"scenes": 1, "image": {"width": 64, "height": 48},
         "objects": [{"model": "cup", "size_mm": 300}],
         "layout": {"kind": "table", "radius_mm": 400},
         "camera": {"trajectory": "orbit", "views": 4, "radius_mm": 20, "elevation_deg": 10}})",
       "camera.radius_mm"},
      {"impossible_visibility",
       TinyWith(
           kGoodObjects,
           R"(, "visibility": {"mode": "sequence", "range": [0.0, 0.001], "max_layouts": 2, "candidates_factor": 2})"),
       "visibility.range"},
      {"not_json", "{\"scenes\": 1,", ""},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path cfg = tmp.path() / (std::string("occ_bad_") + c.name + ".json");
    {
      std::ofstream f(cfg);
      f << c.config;
    }
    const fs::path out = tmp.path() / (std::string("occ_bad_out_") + c.name);
    const RunResult r = Occbench("generate --config " + cfg.string() + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(cfg.string()), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(c.field), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out)) << r.out;
    // No staging folder left beside it either.
    for (const auto& e : fs::directory_iterator(out.parent_path()))
      EXPECT_EQ(e.path().filename().string().find(out.filename().string() + ".tmp"),
                std::string::npos)
          << e.path();
    fs::remove(cfg);
  }
}

TEST(Generate, VisibilityOverrideAndBadPreset) {
  EXPECT_EQ(Occbench("generate --preset nope --out /tmp/x").status, 2);
  EXPECT_EQ(Occbench("generate --preset tiny --visibility 0.9:0.1 --out /tmp/x").status, 2);
  EXPECT_EQ(Occbench("generate --out /tmp/x").status, 2);
}

// A narrow per-view bin that independent occluder draws do not reach from
// most of these cameras (visibility 0.45 to 0.5 of a duck behind table-top
// teapots and cups seen from up to 60 degrees): every image holds the duck
// in the bin, counted from its written masks, and the bytes do not depend
// on the thread count.
TEST(Generate, PerViewReachesANarrowBin) {
  const TempFolder tmp("occ_generate_cli");
  const fs::path cfg = tmp.path() / "occ_pv.json";
  {
    std::ofstream f(cfg);
    f << R"({"name": "pv", "split": "train", "scenes": 2, "seed": 5,
      "image": {"width": 160, "height": 120, "hfov_deg": 55, "rgb_samples": 1},
      "objects": [{"model": "duck", "size_mm": 110, "role": "target"},
                  {"model": ["teapot", "cup"], "size_mm": 120, "count": [1, 2], "role": "distractor"}],
      "layout": {"kind": "table", "radius_mm": 220},
      "camera": {"trajectory": "hemisphere", "views": 6, "radius_mm": [480, 700],
                 "elevation_range_deg": [5, 60]},
      "visibility": {"mode": "per-view", "range": [0.45, 0.5], "max_tries": 10}})";
  }
  const fs::path a = tmp.path() / "occ_pv_1", b = tmp.path() / "occ_pv_2";
  const RunResult r =
      Occbench("generate --config " + cfg.string() + " --threads 1 --out " + a.string());
  ASSERT_EQ(r.status, 0) << r.out;
  ASSERT_EQ(
      Occbench("generate --config " + cfg.string() + " --threads 2 --out " + b.string()).status, 0);
  EXPECT_EQ(ReadText(a / "MANIFEST.sha256"), ReadText(b / "MANIFEST.sha256"));
  int images = 0;
  for (const char* scene : {"000000", "000001"}) {
    const fs::path dir = a / "train" / scene;
    const nlohmann::json info = nlohmann::json::parse(ReadText(dir / "scene_gt_info.json"));
    const nlohmann::json gt = nlohmann::json::parse(ReadText(dir / "scene_gt.json"));
    ASSERT_EQ(info.size(), 6u);
    for (const auto& [im, entries] : info.items()) {
      ASSERT_EQ(entries.size(), 1u);  // the duck; occluders are not annotated
      EXPECT_EQ(gt[im][0]["obj_id"], 1);
      char name[32];
      std::snprintf(name, sizeof name, "%06d_000000.png", std::stoi(im));
      int visib = 0, all = 0;
      for (uint8_t p : occ::ReadPngGray8(dir / "mask_visib" / name).data) visib += p != 0;
      for (uint8_t p : occ::ReadPngGray8(dir / "mask" / name).data) all += p != 0;
      // px_count_all also counts the silhouette outside the image.
      const int px_all = entries[0]["px_count_all"];
      EXPECT_EQ(entries[0]["px_count_visib"], visib) << scene << " " << im;
      EXPECT_GE(px_all, all);
      const double f = double(visib) / px_all;
      EXPECT_GE(f, 0.45) << scene << " " << im;
      EXPECT_LE(f, 0.5) << scene << " " << im;
      ++images;
    }
  }
  EXPECT_EQ(images, 12);
  for (const auto& p : {a, b}) fs::remove_all(p);
  fs::remove(cfg);
}

}  // namespace
}  // namespace occ::test
