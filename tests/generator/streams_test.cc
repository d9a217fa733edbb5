// The generator's named random streams (generator/streams.h): the key
// ranges of one Purpose never meet, two streams or two indices give
// different sequences, and a stream's draws do not depend on another's,
// neither in isolation nor in a generated dataset (the light drawn from
// other ranges changes the images and not one camera or pose).
#include "generator/streams.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "generator/config.h"
#include "generator/generator.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"
#include "util/error.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

std::vector<uint64_t> First(Rng rng, int n) {
  std::vector<uint64_t> out;
  for (int i = 0; i < n; ++i) out.push_back(rng.Next());
  return out;
}

TEST(Streams, KeyRangesOfOnePurposeNeverMeet) {
  std::map<Purpose, std::vector<std::pair<uint64_t, uint64_t>>> ranges;  // [first, last]
  for (Stream s : AllStreams()) {
    const StreamKeys k = KeysOf(s);
    ASSERT_GE(k.count, 1u) << static_cast<int>(s);
    ASSERT_LE(k.count - 1, UINT64_MAX - k.first) << static_cast<int>(s);  // no wrap-around
    ranges[k.purpose].emplace_back(k.first, k.first + (k.count - 1));
  }
  for (auto& [purpose, list] : ranges) {
    std::sort(list.begin(), list.end());
    for (size_t i = 1; i < list.size(); ++i)
      EXPECT_LT(list[i - 1].second, list[i].first)
          << "purpose " << static_cast<int>(purpose) << ": [" << list[i - 1].first << ", "
          << list[i - 1].second << "] meets [" << list[i].first << ", " << list[i].second << "]";
  }
  // Every stream is listed once.
  std::vector<Stream> all = AllStreams();
  std::sort(all.begin(), all.end());
  EXPECT_EQ(std::adjacent_find(all.begin(), all.end()), all.end());
  EXPECT_EQ(all.size(), static_cast<size_t>(Stream::kExtraAppearance) + 1);
}

TEST(Streams, TwoStreamsOrTwoIndicesGiveDifferentSequences) {
  const uint64_t seed = 17;
  // Same arguments, same sequence.
  EXPECT_EQ(First(StreamRng(seed, 2, 3, Stream::kLight), 8),
            First(StreamRng(seed, 2, 3, Stream::kLight), 8));
  // Streams that share a view (and, for some, a Purpose) differ.
  std::vector<std::vector<uint64_t>> seen;
  for (Stream s : AllStreams()) {
    const std::vector<uint64_t> v = First(StreamRng(seed, 2, 3, s), 8);
    for (const auto& other : seen) EXPECT_NE(v, other) << static_cast<int>(s);
    seen.push_back(v);
  }
  // Indices of one stream differ, and so do neighbouring streams of one
  // Purpose at their boundary (kOccluderDraw's last key against
  // kAimedOccluderModels' first).
  EXPECT_NE(First(StreamRng(seed, 0, 0, Stream::kOccluderDraw, 0), 8),
            First(StreamRng(seed, 0, 0, Stream::kOccluderDraw, 1), 8));
  EXPECT_NE(
      First(StreamRng(seed, 0, 0, Stream::kOccluderDraw, KeysOf(Stream::kOccluderDraw).count - 1),
            8),
      First(StreamRng(seed, 0, 0, Stream::kAimedOccluderModels, 0), 8));
  // The scene and the view are part of the key.
  EXPECT_NE(First(StreamRng(seed, 0, 0, Stream::kLight), 8),
            First(StreamRng(seed, 1, 0, Stream::kLight), 8));
  EXPECT_NE(First(StreamRng(seed, 0, 0, Stream::kLight), 8),
            First(StreamRng(seed, 0, 1, Stream::kLight), 8));
}

TEST(Streams, AStreamDoesNotDependOnAnothersDraws) {
  const std::vector<uint64_t> alone = First(StreamRng(5, 0, 4, Stream::kOccluderDraw, 2), 16);
  Rng other = StreamRng(5, 0, 4, Stream::kOccluderDraw, 1);
  for (int i = 0; i < 1000; ++i) other.Next();
  Rng light = StreamRng(5, 0, 4, Stream::kLight);
  for (int i = 0; i < 1000; ++i) light.Uniform();
  EXPECT_EQ(First(StreamRng(5, 0, 4, Stream::kOccluderDraw, 2), 16), alone);
}

TEST(Streams, IndexPastTheRangeIsRefused) {
  EXPECT_NO_THROW(StreamRng(1, 0, 0, Stream::kLight, 0));
  EXPECT_THROW(StreamRng(1, 0, 0, Stream::kLight, 1), Error);
  EXPECT_THROW(StreamRng(1, 0, 0, Stream::kPlaneAppearance, 1), Error);
}

// A dataset whose lights draw more numbers (a range of ambients, drawn
// after the rest of a light) and another light colour jitter: the images
// change, and the cameras, poses and layouts, drawn from other streams, do
// not.
TEST(Streams, MoreLightDrawsLeaveCamerasAndPosesAlone) {
  const occ::test::TempFolder tmp("occ_streams");
  const std::string base = R"({"name": "s", "scenes": 2, "seed": 9,
    "image": {"width": 64, "height": 48, "hfov_deg": 60, "rgb_samples": 1},
    "objects": [{"model": "duck", "size_mm": 110},
                {"model": ["cup", "teapot"], "size_mm": 90, "count": [1, 3], "role": "distractor"}],
    "layout": {"kind": "table", "radius_mm": 160},
    "camera": {"trajectory": "hemisphere", "views": 3, "radius_mm": [420, 500]},
    "visibility": {"mode": "per-view", "range": [0.05, 1], "max_tries": 20})";
  const GeneratorConfig a = ParseGeneratorConfig(nlohmann::json::parse(base + "}"), "a.json");
  const GeneratorConfig b = ParseGeneratorConfig(
      nlohmann::json::parse(base + R"(, "light": {"ambient": [0.1, 0.6], "color_jitter": 0.3}})"),
      "b.json");
  GenerateOptions o;
  o.threads = 2;
  o.out = (tmp.path() / "a").string();
  Generate(a, o);
  o.out = (tmp.path() / "b").string();
  Generate(b, o);
  for (const char* scene : {"000000", "000001"}) {
    const fs::path da = tmp.path() / "a" / "test" / scene, db = tmp.path() / "b" / "test" / scene;
    for (const char* f :
         {"scene_camera.json", "scene_gt.json", "scene_gt_info.json", "scene_gt_ellipsoid.json"}) {
      const std::string ta = occ::test::ReadText(da / f);
      ASSERT_FALSE(ta.empty()) << scene << "/" << f;
      EXPECT_EQ(ta, occ::test::ReadText(db / f)) << scene << "/" << f;
    }
    EXPECT_NE(occ::test::ReadText(da / "rgb" / "000000.png"),
              occ::test::ReadText(db / "rgb" / "000000.png"))
        << scene;
  }
}

}  // namespace
}  // namespace occ
