// 2D scoring over categories (detections that carry a category): the same
// as over obj_id when the two coincide one to one, and worked out by hand
// when two obj_ids share a category.
#include <gtest/gtest.h>

#include "bench/score2d.h"
#include "tests/bench/score2d_items.h"
#include "util/error.h"

namespace occ {
namespace {

using test::Det;
using test::Gt;

const Ellipse kA{50, 50, 20, 10, 0}, kB{200, 50, 20, 10, 0.5}, kC{120, 150, 15, 12, 1.0};

Metrics2d ByCategory(const ModelCategories& cats, std::vector<GtItem> gts,
                     std::vector<Detection> dets, int images) {
  ToCategoryClasses(cats, &gts, &dets);
  return Evaluate2d(gts, dets, images, 0, 1);
}

TEST(Score2dCategory, OneToOneEqualsObjId) {
  // Three objects, three categories; a mix of hits, a wrong class and a miss
  // over two images.
  const ModelCategories cats = {{1, "duck"}, {2, "cup"}, {3, "teapot"}};
  const std::vector<GtItem> gts = {Gt(0, 1, kA), Gt(0, 2, kB), Gt(1, 3, kC), Gt(1, 2, kA)};
  const std::vector<Detection> by_obj = {Det(0, 1, "", kA, 0.9), Det(0, 2, "", kB, 0.4),
                                         Det(0, 3, "", kC, 0.8), Det(1, 3, "", kC, 0.7),
                                         Det(1, 2, "", kB, 0.6)};
  std::vector<Detection> by_cat = by_obj;
  for (Detection& d : by_cat) {
    d.category = cats.at(d.obj_id);
    d.obj_id = 0;
  }
  const Metrics2d a = Evaluate2d(gts, by_obj, 2, 0, 1);
  const Metrics2d b = ByCategory(cats, gts, by_cat, 2);
  EXPECT_EQ(a.classes, 3);
  EXPECT_EQ(b.classes, 3);
  EXPECT_EQ(a.ap, b.ap);
  EXPECT_EQ(a.mr, b.mr);
  EXPECT_EQ(a.ap_theta, b.ap_theta);
}

TEST(Score2dCategory, TwoObjIdsOfOneCategoryAreOneClass) {
  // Two cup variants (obj 1 at A, obj 2 at B) in one image. A detection at A
  // that names obj 2: by obj_id, obj 1 has no detection (AP 0) and obj 2 a
  // false positive (AP 0): AP* 0. By category "cup" the one class has two
  // GTs and the detection hits A: recall 1/2 at precision 1, monotone
  // precision 1 for the 51 recall points 0..0.50 and 0 beyond:
  // AP = 100 * 51 / 101 at every IoU threshold.
  const ModelCategories cats = {{1, "cup"}, {2, "cup"}, {3, "duck"}};
  const std::vector<GtItem> gts = {Gt(0, 1, kA), Gt(0, 2, kB)};
  const Metrics2d by_obj = Evaluate2d(gts, {Det(0, 2, "", kA, 0.9)}, 1, 0, 1);
  EXPECT_EQ(by_obj.classes, 2);
  EXPECT_DOUBLE_EQ(by_obj.AP_star, 0);
  const Metrics2d by_cat = ByCategory(cats, gts, {Det(0, 0, "cup", kA, 0.9)}, 1);
  EXPECT_EQ(by_cat.classes, 1);
  EXPECT_EQ(by_cat.gts, 2);
  EXPECT_NEAR(by_cat.AP_star, 100.0 * 51 / 101, 1e-9);
  EXPECT_NEAR(by_cat.AP80, 100.0 * 51 / 101, 1e-9);
  // Both cups found: AP 100 over the one class.
  EXPECT_NEAR(
      ByCategory(cats, gts, {Det(0, 0, "cup", kB, 0.9), Det(0, 0, "cup", kA, 0.8)}, 1).AP_star, 100,
      1e-9);
}

TEST(Score2dCategory, ClassesAreTheSortedCategories) {
  const ModelCategories cats = {{1, "teapot"}, {2, "cup"}, {5, "cup"}, {7, "duck"}};
  std::vector<GtItem> gts = {Gt(0, 1, kA), Gt(0, 5, kB), Gt(0, 7, kC)};
  std::vector<Detection> dets = {Det(0, 0, "duck", kA, 1)};
  ToCategoryClasses(cats, &gts, &dets);
  EXPECT_EQ(gts[0].obj_id, 3);  // cup 1, duck 2, teapot 3
  EXPECT_EQ(gts[1].obj_id, 1);
  EXPECT_EQ(gts[2].obj_id, 2);
  EXPECT_EQ(dets[0].obj_id, 2);
  std::vector<Detection> unknown = {Det(0, 0, "spider", kA, 1)};
  EXPECT_THROW(ToCategoryClasses(cats, &gts, &unknown), Error);
}

}  // namespace
}  // namespace occ
