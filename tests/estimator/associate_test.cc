// Association of detections with instances (estimator/associate.h) on a
// hand-built image: circles, whose IoU when concentric is (r / R)^2, so
// every IoU below is known without computing it.
#include "estimator/associate.h"

#include <gtest/gtest.h>

#include "util/error.h"

namespace occ {
namespace {

Ellipse Circle(double cx, double cy, double r) { return {cx, cy, r, r, 0}; }

// One scene, one image, two visible GTs: instance 0 (obj 1) a circle of
// radius 10 at (50, 50), instance 1 (obj 2) one at (150, 50); both objects
// are cups. A third, invisible GT (instance 2, obj 1) sits on instance 0.
std::map<int, SceneAnnotations> Scenes() {
  SceneAnnotations s;
  s.camera[0] = ImageCamera{};
  GtPose p1, p2;
  p1.obj_id = 1;
  p2.obj_id = 2;
  s.gt[0] = {p1, p2, p1};
  GtInfo visible, hidden;
  visible.px_count_visib = 300;
  hidden.px_count_visib = 0;
  s.gt_info[0] = {visible, visible, hidden};
  GtEllipse a, b, c;
  a.inst_id = 0;
  a.ellipse = Circle(50, 50, 10);
  b.inst_id = 1;
  b.ellipse = Circle(150, 50, 10);
  c.inst_id = 2;
  c.ellipse = Circle(50, 50, 10);
  s.gt_ellipse[0] = {a, b, c};
  s.ellipsoids = {{0, 1, {}}, {1, 2, {}}, {2, 1, {}}};
  return {{0, s}};
}

const ModelCategories kCategories = {{1, "cup"}, {2, "cup"}};

Detection Det(Ellipse e, const std::string& category, int obj_id = 0) {
  Detection d;
  d.scene_id = 0;
  d.im_id = 0;
  d.category = category;
  d.obj_id = obj_id;
  d.score = 0.5;
  d.bbox = {e.cx - e.a, e.cy - e.b, 2 * e.a, 2 * e.b};
  d.ellipse = e;
  return d;
}

TEST(AssociateGt, TwoGtsThreeDetections) {
  // File order: det 0 overlaps instance 0 at IoU (10/12)^2 = 0.694 and would
  // take it, but det 1 overlaps it exactly (IoU 1) and is taken first (best
  // IoU first); det 2 overlaps instance 1 at (10/15)^2 = 0.444 < 0.5.
  const std::vector<Detection> dets = {Det(Circle(50, 50, 12), "cup"),
                                       Det(Circle(50, 50, 10), "cup"),
                                       Det(Circle(150, 50, 15), "cup")};
  const Association a =
      AssociateDetections(dets, Scenes(), kCategories, AssociationMode::kGt, "d.json");
  EXPECT_EQ(a.matched, 1);
  EXPECT_EQ(a.unmatched, 2);
  ASSERT_EQ(a.detections.size(), 1u);
  const Detection& d = a.detections[0];
  EXPECT_EQ(d.inst_id, 0);
  EXPECT_EQ(d.obj_id, 1);
  EXPECT_TRUE(d.category.empty());
  EXPECT_DOUBLE_EQ(d.ellipse->a, 10);  // det 1, the exact one
}

TEST(AssociateGt, OneToOneAcrossObjIdsOfOneCategory) {
  // Without the exact detection, det 0 takes instance 0; a detection of
  // category cup at instance 1 (obj 2) takes it: same category, other obj_id.
  const std::vector<Detection> dets = {Det(Circle(50, 50, 12), "cup"),
                                       Det(Circle(150, 50, 11), "cup")};
  const Association a =
      AssociateDetections(dets, Scenes(), kCategories, AssociationMode::kGt, "d.json");
  ASSERT_EQ(a.detections.size(), 2u);
  EXPECT_EQ(a.detections[0].inst_id, 0);
  EXPECT_EQ(a.detections[1].inst_id, 1);
  EXPECT_EQ(a.detections[1].obj_id, 2);
  EXPECT_EQ(a.unmatched, 0);
}

TEST(AssociateGt, TiesGoToTheEarlierDetection) {
  Detection first = Det(Circle(150, 50, 11), "cup");
  Detection second = first;
  first.score = 0.1;  // the score does not decide
  second.score = 0.9;
  const Association a =
      AssociateDetections({first, second}, Scenes(), kCategories, AssociationMode::kGt, "d.json");
  ASSERT_EQ(a.detections.size(), 1u);
  EXPECT_DOUBLE_EQ(a.detections[0].score, 0.1);
  EXPECT_EQ(a.unmatched, 1);
}

TEST(AssociateGt, ObjIdDetectionsMatchTheirObjIdOnly) {
  // obj 2 sits at instance 1, not instance 0: the exact circle on instance 0
  // claiming obj 2 finds nothing; claiming obj 1 it finds instance 0 (the
  // invisible instance 2 on the same spot is never a candidate).
  const Association wrong = AssociateDetections({Det(Circle(50, 50, 10), "", 2)}, Scenes(),
                                                kCategories, AssociationMode::kGt, "d.json");
  EXPECT_EQ(wrong.matched, 0);
  EXPECT_EQ(wrong.unmatched, 1);
  const Association right = AssociateDetections({Det(Circle(50, 50, 10), "", 1)}, Scenes(),
                                                kCategories, AssociationMode::kGt, "d.json");
  ASSERT_EQ(right.detections.size(), 1u);
  EXPECT_EQ(right.detections[0].inst_id, 0);
}

TEST(AssociateGt, BoxOnlyDetectionsUseTheInscribedEllipse) {
  // Box [140, 40, 20, 20]: inscribed circle of radius 10.5 at (150, 50),
  // IoU (10 / 10.5)^2 = 0.907 with instance 1.
  Detection d = Det(Circle(150, 50, 10), "cup");
  d.ellipse.reset();
  const Association a =
      AssociateDetections({d}, Scenes(), kCategories, AssociationMode::kGt, "d.json");
  ASSERT_EQ(a.detections.size(), 1u);
  EXPECT_EQ(a.detections[0].inst_id, 1);
}

TEST(AssociateGt, IgnoresTheInstIdsOfTheFile) {
  // A wrong inst_id (1 on instance 0's circle) is replaced, and counted.
  std::vector<Detection> dets = {Det(Circle(50, 50, 10), "cup"), Det(Circle(150, 50, 10), "cup")};
  dets[0].inst_id = 1;
  const Association a =
      AssociateDetections(dets, Scenes(), kCategories, AssociationMode::kGt, "d.json");
  ASSERT_EQ(a.detections.size(), 2u);
  EXPECT_EQ(a.detections[0].inst_id, 0);
  EXPECT_EQ(a.detections[1].inst_id, 1);
  EXPECT_EQ(a.ignored_inst_ids, 1);
}

TEST(AssociateInstId, RefusesDetectionsWithoutInstIdPointingAtGt) {
  std::vector<Detection> dets = {Det(Circle(50, 50, 10), "", 1), Det(Circle(150, 50, 10), "", 2)};
  dets[0].inst_id = 0;
  try {
    AssociateDetections(dets, Scenes(), kCategories, AssociationMode::kInstId, "d.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.field(), "detections[1].inst_id");
    EXPECT_NE(e.message().find("--associate gt"), std::string::npos) << e.message();
  }
}

TEST(AssociateInstId, CategoryDetectionsGetTheirInstancesObjId) {
  Detection d = Det(Circle(150, 50, 10), "cup");
  d.inst_id = 1;
  const Association a =
      AssociateDetections({d}, Scenes(), kCategories, AssociationMode::kInstId, "d.json");
  ASSERT_EQ(a.detections.size(), 1u);
  EXPECT_EQ(a.detections[0].obj_id, 2);
  EXPECT_TRUE(a.detections[0].category.empty());
  d.category = "duck";
  try {
    AssociateDetections({d}, Scenes(), kCategories, AssociationMode::kInstId, "d.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "detections[0].category");
  }
}

TEST(Associate, ParsesOnlyGt) {
  EXPECT_EQ(ParseAssociation("gt"), AssociationMode::kGt);
  try {
    ParseAssociation("hungarian");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "--associate");
  }
}

}  // namespace
}  // namespace occ
