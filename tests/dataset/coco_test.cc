// COCO RLE as pycocotools' maskApi.c, checked on hand-worked examples, and
// the instances file structure.
#include "dataset/coco.h"

#include <gtest/gtest.h>

#include <array>
#include <random>

#include "util/error.h"

namespace occ {
namespace {

TEST(CocoRle, HandWorked3x3) {
  // Row-major
  //   0 1 0
  //   0 1 1
  //   0 0 0
  // Column-major (Fortran) order reads 0 0 0 | 1 1 0 | 0 1 0, i.e. runs
  // 3 zeros, 2 ones, 2 zeros, 1 one, 1 zero.
  const uint8_t mask[9] = {0, 1, 0, 0, 1, 1, 0, 0, 0};
  const Rle rle = EncodeRle(mask, 3, 3);
  EXPECT_EQ(rle.counts, (std::vector<uint32_t>{3, 2, 2, 1, 1}));
  EXPECT_EQ(RleArea(rle), 3);
  // String: 3, 2, 2 as themselves ('0' + n); then 1 - 2 = -1 twice: the
  // group -1 & 0x1f = 31 has the sign bit 0x10 set and -1 >> 5 == -1, so
  // one char 48 + 31 = 'O'.
  EXPECT_EQ(RleCountsToString(rle.counts), "322OO");
  EXPECT_EQ(DecodeRle(rle), std::vector<uint8_t>(mask, mask + 9));
}

TEST(CocoRle, FirstPixelSetStartsWithZeroRun) {
  const uint8_t mask[4] = {1, 1, 1, 0};  // 2x2: column 0 = 1 1, column 1 = 1 0
  const Rle rle = EncodeRle(mask, 2, 2);
  EXPECT_EQ(rle.counts, (std::vector<uint32_t>{0, 3, 1}));
  EXPECT_EQ(RleCountsToString(rle.counts), "031");
}

TEST(CocoRle, MultiCharGroups) {
  // 100 = 0b11_00100: low group 4 with "more" (0x20): 48 + 36 = 'T', then 3:
  // '3'. 16 has bit 0x10 set with nothing above, which would read as
  // negative, so a zero group follows: 48 + (16 | 0x20) = '`', then '0'.
  EXPECT_EQ(RleCountsToString({100}), "T3");
  EXPECT_EQ(RleCountsToString({16}), "`0");
  // {1, 20, 1, 4}: '1'; 20 = group 20 with the sign bit set, so 'd' (48 +
  // (20 | 0x20)) and '0'; '1'; at i = 3 the delta 4 - 20 = -16: group 16
  // (sign set) and -16 >> 5 == -1, so one char 48 + 16 = '@'.
  EXPECT_EQ(RleCountsToString({1, 20, 1, 4}), "1d01@");
  EXPECT_EQ(RleCountsFromString("T3"), std::vector<uint32_t>{100});
  EXPECT_EQ(RleCountsFromString("`0"), std::vector<uint32_t>{16});
  EXPECT_EQ(RleCountsFromString("1d01@"), (std::vector<uint32_t>{1, 20, 1, 4}));
}

TEST(CocoRle, EmptyAndFullMasks) {
  std::vector<uint8_t> zeros(12, 0), ones(12, 7);
  EXPECT_EQ(EncodeRle(zeros.data(), 3, 4).counts, std::vector<uint32_t>{12});
  EXPECT_EQ(EncodeRle(ones.data(), 3, 4).counts, (std::vector<uint32_t>{0, 12}));
  EXPECT_EQ(RleArea(EncodeRle(ones.data(), 3, 4)), 12);
}

TEST(CocoRle, RandomRoundTrips) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    const int h = 1 + rng() % 70, w = 1 + rng() % 90;
    const double p = (rng() % 100) / 100.0;
    std::bernoulli_distribution B(p);
    std::vector<uint8_t> mask(h * w);
    // Blobs and noise: long and short runs, both signs of deltas.
    const int cx = rng() % w, cy = rng() % h, r = 1 + rng() % 40;
    int64_t area = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const bool in = (x - cx) * (x - cx) + (y - cy) * (y - cy) < r * r;
        mask[y * w + x] = (in != B(rng)) ? 1 : 0;
        area += mask[y * w + x];
      }
    }
    const Rle rle = EncodeRle(mask.data(), h, w);
    ASSERT_EQ(DecodeRle(rle), mask);
    ASSERT_EQ(RleArea(rle), area);
    const std::string s = RleCountsToString(rle.counts);
    for (char c : s) ASSERT_TRUE(c >= '0' && c <= 'o') << s;
    ASSERT_EQ(RleCountsFromString(s), rle.counts) << s;
  }
}

TEST(CocoRle, MalformedStringsAreBadInput) {
  EXPECT_THROW(RleCountsFromString("T", "f.json", "segmentation"), Error);
  EXPECT_THROW(RleCountsFromString(" 1", "f.json", "segmentation"), Error);
  Rle bad{2, 2, {1, 5}};
  EXPECT_THROW(DecodeRle(bad), Error);
}

// COCO's box counts whole pixels: [x, y, x_max - x_min + 1, y_max - y_min + 1]
// (pycocotools' toBbox, bop_toolkit's bbox_from_binary_mask).
TEST(Coco, MaskBoxCountsWholePixels) {
  // 4 rows x 5 columns; set pixels at (x, y) = (1, 1), (3, 1), (2, 2).
  const uint8_t mask[20] = {0, 0, 0, 0, 0,  //
                            0, 1, 0, 9, 0,  //
                            0, 0, 1, 0, 0,  //
                            0, 0, 0, 0, 0};
  EXPECT_EQ(CocoMaskBox(mask, 4, 5), (std::array<int, 4>{1, 1, 3, 2}));
  const uint8_t one[6] = {0, 0, 0, 0, 0, 1};
  EXPECT_EQ(CocoMaskBox(one, 2, 3), (std::array<int, 4>{2, 1, 1, 1}));
  const uint8_t none[6] = {0, 0, 0, 0, 0, 0};
  EXPECT_EQ(CocoMaskBox(none, 2, 3), (std::array<int, 4>{0, 0, 0, 0}));
}

TEST(Coco, InstancesStructure) {
  const uint8_t mask[9] = {0, 1, 0, 0, 1, 1, 0, 0, 0};
  CocoImage im{CocoImageId(2, 5), "train/000002/rgb/000005.png", 3, 3, 2, 5};
  CocoAnnotation a;
  a.id = 1;
  a.image_id = im.id;
  a.category_id = 4;
  a.segmentation = EncodeRle(mask, 3, 3);
  a.bbox = {1, 0, 2, 2};
  a.bbox_obj = {0, 0, 3, 3};
  a.ignore = true;
  a.ellipse = Ellipse{1.5, 1, 2, 1, 0.25};
  a.visib_fract = 0.5;
  a.inst_id = 3;
  const Json j = BuildCocoInstances({im}, {a}, {{4, "duck", "object"}}, {{"description", "test"}});
  EXPECT_EQ(im.id, 2000005);
  EXPECT_EQ(j["images"][0]["file_name"], "train/000002/rgb/000005.png");
  EXPECT_EQ(j["images"][0]["im_id"], 5);
  const Json& ja = j["annotations"][0];
  EXPECT_EQ(ja["segmentation"]["size"], Json::array({3, 3}));
  EXPECT_EQ(ja["segmentation"]["counts"], "322OO");
  EXPECT_EQ(ja["area"], 3);
  EXPECT_EQ(ja["bbox"], Json::array({1, 0, 2, 2}));
  EXPECT_EQ(ja["bbox_obj"], Json::array({0, 0, 3, 3}));
  EXPECT_EQ(ja["iscrowd"], 0);  // never tied to ignore
  EXPECT_EQ(ja["ignore"], 1);
  EXPECT_EQ(ja["category_id"], 4);
  EXPECT_EQ(ja["ellipse"], Json::array({1.5, 1.0, 2.0, 1.0, 0.25}));
  EXPECT_EQ(ja["inst_id"], 3);
  EXPECT_EQ(j["categories"][0]["name"], "duck");
  EXPECT_EQ(j["info"]["description"], "test");
  a.ellipse.reset();
  EXPECT_TRUE(BuildCocoInstances({im}, {a}, {})["annotations"][0]["ellipse"].is_null());
}

}  // namespace
}  // namespace occ
