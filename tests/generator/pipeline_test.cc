// Generation's pipeline (issue 17): one pipeline over every view of every
// scene (a scene planned when its first view is due, frames encoded and
// written in parallel behind the renderer, each scene added once its last
// frame is written). The bytes depend on no thread count, across scene
// boundaries too, in sequence, per-view and unplanned scenes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "dataset/layout.h"
#include "generator/config.h"
#include "generator/generator.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"

namespace occ {
namespace {

namespace fs = std::filesystem;
using occ::test::ReadText;

GeneratorConfig Config(const std::string& visibility, int scenes, int views) {
  const std::string text = R"({"name": "pipe", "split": "train", "seed": 9, "scenes": )" +
                           std::to_string(scenes) + R"(,
      "image": {"width": 96, "height": 72, "hfov_deg": 55, "rgb_samples": 2},
      "objects": [{"model": "duck", "size_mm": 110, "role": "target"},
                  {"model": ["teapot", "cup"], "size_mm": 120, "count": [1, 3],
                   "role": "distractor"}],
      "layout": {"kind": "table", "radius_mm": 220},
      "camera": {"trajectory": "hemisphere", "views": )" +
                           std::to_string(views) + R"(, "radius_mm": [480, 700],
                 "elevation_range_deg": [10, 60]},
      "visibility": )" + visibility +
                           "}";
  return ParseGeneratorConfig(nlohmann::json::parse(text), "pipe.json");
}

struct Run {
  GenerateSummary summary;
  std::string manifest;
};

Run Gen(const GeneratorConfig& c, const fs::path& out, int threads) {
  GenerateOptions o;
  o.out = out.string();
  o.threads = threads;
  Run r;
  r.summary = Generate(c, o);
  r.manifest = ReadText(out / "MANIFEST.sha256");
  return r;
}

void ExpectSameBytesForOneTwoAndThreeThreads(const GeneratorConfig& c) {
  const test::TempFolder tmp("occ_pipeline");
  const Run one = Gen(c, tmp.path() / "t1", 1);
  EXPECT_EQ(one.summary.scenes, c.scenes);
  EXPECT_EQ(one.summary.images, c.scenes * c.camera.views);
  EXPECT_GE(one.summary.annotations, one.summary.images);  // the duck in every image
  ASSERT_FALSE(one.manifest.empty());
  // Every scene's images and JSON files are listed.
  for (int s = 0; s < c.scenes; ++s) {
    const std::string scene = SceneDir("", c.split, s).generic_string();
    EXPECT_NE(one.manifest.find(scene + "/scene_gt.json"), std::string::npos) << s;
    EXPECT_NE(one.manifest.find(scene + "/rgb/" + Pad6(c.camera.views - 1) + ".png"),
              std::string::npos)
        << s;
  }
  for (int threads : {2, 3}) {
    const Run r = Gen(c, tmp.path() / ("t" + std::to_string(threads)), threads);
    EXPECT_EQ(r.manifest, one.manifest) << threads << " threads";
    EXPECT_EQ(r.summary.dataset_hash, one.summary.dataset_hash);
    EXPECT_EQ(r.summary.annotations, one.summary.annotations);
  }
}

TEST(GeneratePipeline, UnplannedScenesSameBytesForAnyThreadCount) {
  ExpectSameBytesForOneTwoAndThreeThreads(Config(R"({"mode": "none"})", 4, 3));
}

TEST(GeneratePipeline, PerViewScenesSameBytesForAnyThreadCount) {
  ExpectSameBytesForOneTwoAndThreeThreads(
      Config(R"({"mode": "per-view", "range": [0.3, 0.9], "max_tries": 10})", 3, 4));
}

TEST(GeneratePipeline, SequenceScenesSameBytesForAnyThreadCount) {
  ExpectSameBytesForOneTwoAndThreeThreads(
      Config(R"({"mode": "sequence", "range": [0.2, 1.0]})", 3, 4));
}

}  // namespace
}  // namespace occ
