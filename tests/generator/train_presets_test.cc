// The training presets beside duck-train (cups-train, fruit-train) and the
// randomisation they use: every target's visibility in [0.1, 1] in every
// image, counted from the written masks; per-instance colours and textures,
// random background colours and an ambient range that vary what they claim
// (read back from the images, rendered with ambient light only so that a
// pixel's colour is its albedo); and the new options at their defaults
// changing no byte.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "dataset/layout.h"
#include "dataset/png_io.h"
#include "dataset/verify.h"
#include "generator/config.h"
#include "generator/generator.h"
#include "tests/common/cli.h"
#include "util/error.h"

namespace occ {
namespace {

namespace fs = std::filesystem;
using occ::test::ReadText;

fs::path Temp(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

fs::path Gen(const GeneratorConfig& c, const std::string& name, int threads = 2) {
  const fs::path dir = Temp(name);
  GenerateOptions o;
  o.out = dir.string();
  o.threads = threads;
  Generate(c, o);
  return dir;
}

GeneratorConfig Parse(const std::string& text) {
  return ParseGeneratorConfig(nlohmann::json::parse(text), "test.json");
}

// Every GT of every image of `dir`: visib_fract from the masks (visible
// pixels over px_count_all, which also counts the silhouette outside the
// image) and from the file; returns the number of GTs seen.
int CheckVisibilityInRange(const fs::path& dir, const GeneratorConfig& c, double lo, double hi) {
  int seen = 0;
  for (int s = 0; s < c.scenes; ++s) {
    const fs::path scene = SceneDir(dir, c.split, s);
    const nlohmann::json info = nlohmann::json::parse(ReadText(scene / "scene_gt_info.json"));
    EXPECT_EQ(static_cast<int>(info.size()), c.camera.views) << scene;
    for (const auto& [im, entries] : info.items()) {
      for (size_t k = 0; k < entries.size(); ++k) {
        int visib = 0;
        for (uint8_t p : ReadPngGray8(MaskVisibPath(scene, std::stoi(im), k)).data) visib += p != 0;
        const double px_all = entries[k]["px_count_all"];
        EXPECT_GT(px_all, 0) << scene << " " << im << " " << k;
        if (!(px_all > 0)) continue;
        const double from_masks = visib / px_all;
        EXPECT_GE(from_masks, lo) << scene << " image " << im << " gt " << k;
        EXPECT_LE(from_masks, hi) << scene << " image " << im << " gt " << k;
        EXPECT_GE(entries[k]["visib_fract"].get<double>(), lo);
        EXPECT_LE(entries[k]["visib_fract"].get<double>(), hi);
        ++seen;
      }
    }
  }
  return seen;
}

TEST(TrainPresets, TrainSplitsWithSeedsOfTheirOwn) {
  std::set<uint64_t> test_seeds = {101};
  for (const char* t : {"tiny", "duck", "cups", "fruit"}) test_seeds.insert(LoadPreset(t).seed);
  std::set<uint64_t> train_seeds;
  for (const char* name : {"duck-train", "cups-train", "fruit-train"}) {
    const GeneratorConfig c = LoadPreset(name);
    EXPECT_EQ(c.split, "train") << name;
    EXPECT_EQ(c.visibility.mode, VisibilityMode::kPerView) << name;
    EXPECT_EQ(c.visibility.min, 0.1) << name;
    EXPECT_EQ(c.visibility.max, 1.0) << name;
    for (uint64_t t : test_seeds) {
      // Far apart: no seed of one set lies within the other's scene count.
      EXPECT_GT(c.seed > t ? c.seed - t : t - c.seed, 100u) << name;
    }
    EXPECT_TRUE(train_seeds.insert(c.seed).second) << name;
  }
}

// cups-train, small: several cups (all targets), the preset's orbit.
TEST(TrainPresets, CupsTrainKeepsEveryCupInTheRange) {
  GeneratorConfig c = LoadPreset("cups-train");
  c.scenes = 2;
  c.camera.views = 3;
  c.width = 160;
  c.height = 120;
  const fs::path dir = Gen(c, "occ_cups_train");
  EXPECT_GE(CheckVisibilityInRange(dir, c, 0.1, 1.0),
            2 * 3 * 10);  // >= 10 cups an image
  const VerifyReport r = VerifyDataset(dir, 2);
  EXPECT_TRUE(r.ok()) << r.Summary(50);
  fs::remove_all(dir);
}

// fruit-train, small: no occluder to redraw, so views come from redrawn
// cameras (visibility.camera_redraws); the bytes do not depend on threads.
TEST(TrainPresets, FruitTrainKeepsEveryFruitInTheRangeWithAnyThreads) {
  GeneratorConfig c = LoadPreset("fruit-train");
  c.scenes = 3;
  c.camera.views = 4;
  const fs::path a = Gen(c, "occ_fruit_train_1", 1);
  const fs::path b = Gen(c, "occ_fruit_train_2", 2);
  EXPECT_GE(CheckVisibilityInRange(a, c, 0.1, 1.0),
            3 * 4 * 3);  // >= 3 fruit an image
  EXPECT_EQ(ReadText(a / "MANIFEST.sha256"), ReadText(b / "MANIFEST.sha256"));
  const VerifyReport r = VerifyDataset(a, 2);
  EXPECT_TRUE(r.ok()) << r.Summary(50);
  fs::remove_all(a);
  fs::remove_all(b);
}

// A fruit (target) and three cups (annotated distractors, one shape) lit by
// ambient light alone: a pixel's colour is its albedo, sRGB-encoded.
std::string LookConfig(const std::string& cup_extra, const std::string& light,
                       const std::string& background) {
  return R"({"name": "look", "split": "train", "seed": 5, "scenes": 2,
    "image": {"width": 128, "height": 96, "hfov_deg": 60, "rgb_samples": 1},
    "objects": [{"model": "fruit", "size_mm": 90, "count": 1, "role": "target", "vary_shape": false},
                {"model": "cup", "size_mm": 90, "count": 3, "role": "distractor",
                 "vary_shape": false)" +
         cup_extra + R"(}],
    "layout": {"kind": "table", "radius_mm": 170, "ground_plane": false},
    "camera": {"trajectory": "orbit", "views": 2, "radius_mm": 620, "elevation_deg": 40},
    "light": )" +
         light + R"(, "background": )" + background + "}";
}
const char* kAmbientOnly = R"({"intensity": 0, "ambient": 1, "color_jitter": 0})";
const char* kSolid = R"({"kind": "solid"})";

using Rgb = std::array<int, 3>;

// The colours of each GT's visible pixels: [scene][image][gt] -> colours.
std::vector<std::vector<std::vector<std::set<Rgb>>>> InstanceColours(const fs::path& dir,
                                                                     const GeneratorConfig& c) {
  std::vector<std::vector<std::vector<std::set<Rgb>>>> out(c.scenes);
  for (int s = 0; s < c.scenes; ++s) {
    const fs::path scene = SceneDir(dir, c.split, s);
    const nlohmann::json gt = nlohmann::json::parse(ReadText(scene / "scene_gt.json"));
    for (int im = 0; im < c.camera.views; ++im) {
      const ImageRgb8 rgb = ReadPngRgb8(RgbPath(scene, im));
      std::vector<std::set<Rgb>> per_gt(gt[std::to_string(im)].size());
      for (size_t k = 0; k < per_gt.size(); ++k) {
        const ImageGray8 m = ReadPngGray8(MaskVisibPath(scene, im, k));
        for (size_t p = 0; p < m.data.size(); ++p)
          if (m.data[p] != 0)
            per_gt[k].insert({rgb.data[3 * p], rgb.data[3 * p + 1], rgb.data[3 * p + 2]});
      }
      out[s].push_back(per_gt);
    }
  }
  return out;
}

TEST(Appearance, ColourMixGivesEachDistractorItsOwnColourInEveryScene) {
  const GeneratorConfig plain = Parse(LookConfig("", kAmbientOnly, kSolid));
  const GeneratorConfig mixed =
      Parse(LookConfig(R"(, "appearance": {"color_mix": [1, 1]})", kAmbientOnly, kSolid));
  const fs::path a = Gen(plain, "occ_look_plain"), b = Gen(mixed, "occ_look_mixed");
  const auto ca = InstanceColours(a, plain), cb = InstanceColours(b, mixed);
  std::set<Rgb> plain_cups, fruit_a, fruit_b;
  std::vector<std::set<Rgb>> cups_by_scene(2);
  for (int s = 0; s < 2; ++s) {
    for (int im = 0; im < 2; ++im) {
      ASSERT_EQ(ca[s][im].size(), 4u);
      ASSERT_EQ(cb[s][im].size(), 4u);
      fruit_a.insert(ca[s][im][0].begin(), ca[s][im][0].end());
      fruit_b.insert(cb[s][im][0].begin(), cb[s][im][0].end());
      for (int k = 1; k < 4; ++k) {
        plain_cups.insert(ca[s][im][k].begin(), ca[s][im][k].end());
        // A recoloured cup is one colour (no texture asked for) ...
        EXPECT_LE(cb[s][im][k].size(), 1u) << s << " " << im << " " << k;
        cups_by_scene[s].insert(cb[s][im][k].begin(), cb[s][im][k].end());
      }
    }
  }
  // The model's own colours: one for every cup; the fruit (no appearance)
  // keeps its colour when the cups are recoloured.
  EXPECT_EQ(plain_cups.size(), 1u);
  EXPECT_EQ(fruit_a, fruit_b);
  // ... of its own: three colours a scene (a cup hidden in both views
  // shows none), none of them the model's, none shared between scenes.
  for (int s = 0; s < 2; ++s) {
    EXPECT_GE(cups_by_scene[s].size(), 2u) << s;
    EXPECT_LE(cups_by_scene[s].size(), 3u) << s;
    for (const Rgb& x : cups_by_scene[s]) EXPECT_EQ(plain_cups.count(x), 0u);
  }
  for (const Rgb& x : cups_by_scene[0]) EXPECT_EQ(cups_by_scene[1].count(x), 0u);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Appearance, TextureVariesTheColourInsideEachInstanceAndOnlyDarkens) {
  const GeneratorConfig plain = Parse(LookConfig("", kAmbientOnly, kSolid));
  const GeneratorConfig textured =
      Parse(LookConfig(R"(, "appearance": {"texture": [0.6, 0.6]})", kAmbientOnly, kSolid));
  const fs::path a = Gen(plain, "occ_tex_plain"), b = Gen(textured, "occ_tex");
  const auto ca = InstanceColours(a, plain), cb = InstanceColours(b, textured);
  const Rgb own = *ca[0][0][1].begin();
  int patterned = 0;
  for (int s = 0; s < 2; ++s) {
    for (int im = 0; im < 2; ++im) {
      for (int k = 1; k < 4; ++k) {
        if (cb[s][im][k].size() > 20) ++patterned;  // stripes and checks: many shades
        for (const Rgb& x : cb[s][im][k])
          for (int i = 0; i < 3; ++i) EXPECT_LE(x[i], own[i]);
      }
    }
  }
  EXPECT_GE(patterned, 6);
  fs::remove_all(a);
  fs::remove_all(b);
}

// Background pixels: where depth is 0 (no ground plane here).
std::vector<Rgb> BackgroundColours(const fs::path& dir, const GeneratorConfig& c) {
  std::vector<Rgb> out;
  for (int s = 0; s < c.scenes; ++s) {
    const fs::path scene = SceneDir(dir, c.split, s);
    std::set<Rgb> seen;
    for (int im = 0; im < c.camera.views; ++im) {
      const ImageRgb8 rgb = ReadPngRgb8(RgbPath(scene, im));
      const ImageGray16 depth = ReadPngGray16(DepthPath(scene, im));
      for (size_t p = 0; p < depth.data.size(); ++p)
        if (depth.data[p] == 0)
          seen.insert({rgb.data[3 * p], rgb.data[3 * p + 1], rgb.data[3 * p + 2]});
    }
    EXPECT_EQ(seen.size(), 1u) << "a solid background, one per static scene";
    if (!seen.empty()) out.push_back(*seen.begin());
  }
  return out;
}

TEST(Appearance, RandomBackgroundColoursAreMoreThanAGreyShift) {
  const GeneratorConfig plain = Parse(LookConfig("", kAmbientOnly, kSolid));
  const GeneratorConfig random =
      Parse(LookConfig("", kAmbientOnly, R"({"kind": "solid", "random_color": true})"));
  const fs::path a = Gen(plain, "occ_bg_plain"), b = Gen(random, "occ_bg_random");
  const std::vector<Rgb> pa = BackgroundColours(a, plain), pb = BackgroundColours(b, random);
  ASSERT_EQ(pa.size(), 2u);
  ASSERT_EQ(pb.size(), 2u);
  auto tint_change = [](const Rgb& x, const Rgb& y) {
    const int dr = y[0] - x[0], dg = y[1] - x[1], db = y[2] - x[2];
    return std::abs(dr - dg) + std::abs(dg - db);
  };
  // The default jitter shifts every channel alike (up to 8-bit rounding).
  EXPECT_LE(tint_change(pa[0], pa[1]), 4);
  EXPECT_GT(tint_change(pb[0], pb[1]), 20);
  EXPECT_NE(pb[0], pa[0]);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Appearance, AnAmbientRangeIsDrawnPerLight) {
  const GeneratorConfig c =
      Parse(LookConfig("", R"({"intensity": 0, "ambient": [0.2, 1], "color_jitter": 0})", kSolid));
  const fs::path dir = Gen(c, "occ_ambient");
  const auto colours = InstanceColours(dir, c);
  // The fruit is one colour in a scene (one light a static scene), another
  // in the other scene.
  ASSERT_EQ(colours[0][0][0].size(), 1u);
  ASSERT_EQ(colours[1][0][0].size(), 1u);
  EXPECT_NE(*colours[0][0][0].begin(), *colours[1][0][0].begin());
  const nlohmann::json resolved = nlohmann::json::parse(ReadText(dir / "dataset.json"));
  EXPECT_EQ(resolved["config"]["light"]["ambient"], nlohmann::json::array({0.2, 1}));
  fs::remove_all(dir);
}

// The options at their defaults, spelt out, give the bytes of a config
// without them; the presets that predate them resolve without them.
TEST(Appearance, DefaultsChangeNoByte) {
  const GeneratorConfig without = Parse(LookConfig("", kAmbientOnly, kSolid));
  const std::string spelt =
      R"({"name": "look", "split": "train", "seed": 5, "scenes": 2,
    "image": {"width": 128, "height": 96, "hfov_deg": 60, "rgb_samples": 1},
    "objects": [{"model": "fruit", "size_mm": 90, "count": 1, "role": "target", "vary_shape": false,
                 "appearance": {"color_mix": 0, "texture": [0, 0]}},
                {"model": "cup", "size_mm": 90, "count": 3, "role": "distractor", "vary_shape": false}],
    "layout": {"kind": "table", "radius_mm": 170, "ground_plane": false,
               "plane_appearance": {}},
    "camera": {"trajectory": "orbit", "views": 2, "radius_mm": 620, "elevation_deg": 40},
    "visibility": {"camera_redraws": 0},
    "light": {"intensity": 0, "ambient": [1, 1], "color_jitter": 0},
    "background": {"kind": "solid", "color_jitter": 0.08, "random_color": false}})";
  const fs::path a = Gen(without, "occ_def_a"), b = Gen(Parse(spelt), "occ_def_b");
  EXPECT_EQ(ReadText(a / "MANIFEST.sha256"), ReadText(b / "MANIFEST.sha256"));
  EXPECT_EQ(ReadText(a / "dataset.json"), ReadText(b / "dataset.json"));
  for (const char* name : {"tiny", "duck", "cups", "fruit", "duck-train"}) {
    const std::string j = ToJson(LoadPreset(name)).dump();
    for (const char* key : {"appearance", "camera_redraws", "random_color"})
      EXPECT_EQ(j.find(key), std::string::npos) << name << " " << key;
    EXPECT_EQ(j.find("\"color_jitter\"", j.find("\"background\"")), std::string::npos) << name;
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Appearance, BadValuesNameTheField) {
  auto field_of = [](const std::string& text) -> std::string {
    try {
      Parse(text);
    } catch (const Error& e) {
      return e.field();
    }
    return "(accepted)";
  };
  EXPECT_EQ(field_of(LookConfig(R"(, "appearance": {"color_mix": [0, 2]})", kAmbientOnly, kSolid)),
            "objects[1].appearance.color_mix");
  EXPECT_EQ(field_of(LookConfig(R"(, "appearance": {"hue": 1})", kAmbientOnly, kSolid)),
            "objects[1].appearance.hue");
  EXPECT_EQ(field_of(LookConfig("", R"({"ambient": [0.5, 1.5]})", kSolid)), "light.ambient");
  EXPECT_EQ(field_of(LookConfig("", kAmbientOnly, R"({"color_jitter": -1})")),
            "background.color_jitter");
}

}  // namespace
}  // namespace occ
