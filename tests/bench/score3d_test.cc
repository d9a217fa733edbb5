// 3D scoring against closed-form truth: two equal spheres at distance d
// intersect in a lens of volume pi (4r + d)(2r - d)^2 / 12.
#include "bench/score3d.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace occ {
namespace {

constexpr double kR = 30, kD = 10;

double LensIoU(double r, double d) {
  const double lens = kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12;
  const double ball = 4.0 / 3.0 * kPi * r * r * r;
  return lens / (2 * ball - lens);
}

// Scene 0: inst 0 a sphere, inst 1 an elongated ellipsoid, inst 2 seen well
// but not estimated, inst 3 seen with visib >= 0.1 in only 2 views.
std::map<int, SceneAnnotations> Scenes() {
  SceneAnnotations s;
  const Eigen::Vector3d axes[4] = {{kR, kR, kR}, {50, 20, 10}, {30, 20, 10}, {30, 20, 10}};
  for (int i = 0; i < 4; ++i) {
    InstanceEllipsoid e;
    e.inst_id = i;
    e.obj_id = 1;
    e.ellipsoid.axes = axes[i];
    e.ellipsoid.center = Eigen::Vector3d(200.0 * i, 0, 0);
    s.ellipsoids.push_back(e);
  }
  for (int im = 0; im < 5; ++im) {
    s.camera[im] = ImageCamera();
    for (int i = 0; i < 4; ++i) {
      GtEllipse g;
      g.inst_id = i;
      g.ellipse = Ellipse{100, 100, 20, 10, 0};
      g.visib_fract = 0.5;
      if (i == 3 && im >= 2) g.visib_fract = 0.09;  // below 0.1
      if (i == 2 && im == 4) g.ellipse.reset();     // not in front
      s.gt_ellipse[im].push_back(g);
    }
  }
  return {{0, s}};
}

EstimatesFile Estimates() {
  const auto scenes = Scenes();
  const SceneGtEllipsoid& gt = scenes.at(0).ellipsoids;
  EstimatesFile f;
  f.method = "test";
  EstimateEntry e;
  e.scene_id = 0;
  e.obj_id = 1;
  e.inst_id = 0;
  e.ellipsoid = gt[0].ellipsoid;
  e.ellipsoid.center.x() += kD;
  f.estimates.push_back(e);
  e.inst_id = 1;
  e.ellipsoid = gt[1].ellipsoid;
  // Major axis turned by 30 degrees and reversed (sign ignored).
  Eigen::Matrix3d R =
      Eigen::AngleAxisd(30 * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  R.col(0) *= -1;
  R.col(1) *= -1;
  e.ellipsoid.R = R;
  f.estimates.push_back(e);
  e.inst_id = 3;
  e.ellipsoid = gt[3].ellipsoid;
  f.estimates.push_back(e);
  FailedEstimate x;
  x.scene_id = 0;
  x.inst_id = 2;
  x.obj_id = 1;
  x.reason = "closed form is not an ellipsoid";
  f.failed.push_back(x);
  return f;
}

TEST(Score3d, ClosedFormTruth) {
  const Score3d s = ScoreEstimates(Estimates(), Scenes());
  ASSERT_EQ(s.per_instance.size(), 4u);
  EXPECT_EQ(s.instances, 4);
  EXPECT_EQ(s.estimable, 3);
  EXPECT_EQ(s.estimated, 2);
  EXPECT_EQ(s.failed, 1);
  const InstanceScore3d& sphere = s.per_instance[0];
  EXPECT_NEAR(sphere.O3D, 100 * LensIoU(kR, kD), 0.05);
  EXPECT_NEAR(sphere.position_mm, kD, 1e-12);
  const InstanceScore3d& turned = s.per_instance[1];
  EXPECT_NEAR(turned.angle_deg, 30, 1e-9);
  EXPECT_NEAR(turned.position_mm, 0, 1e-12);
  EXPECT_LT(turned.O3D, 100);
  const InstanceScore3d& missing = s.per_instance[2];
  EXPECT_TRUE(missing.estimable);
  EXPECT_FALSE(missing.estimated);
  EXPECT_EQ(missing.O3D, 0);
  EXPECT_EQ(missing.reason, "closed form is not an ellipsoid");
  EXPECT_EQ(missing.usable_views, 4);
  const InstanceScore3d& few = s.per_instance[3];
  EXPECT_FALSE(few.estimable);
  EXPECT_TRUE(few.estimated);
  EXPECT_NEAR(few.O3D, 100, 1e-6);  // scored, but not averaged
  EXPECT_EQ(few.usable_views, 2);
  // Averages: O3D over the 3 estimable (the failed one as 0); errors over
  // the 2 estimated.
  EXPECT_NEAR(s.O3D, (sphere.O3D + turned.O3D + 0) / 3, 1e-9);
  EXPECT_NEAR(s.angle_deg, (0 + 30) / 2.0, 1e-9);
  EXPECT_NEAR(s.position_mm, (kD + 0) / 2, 1e-9);
}

TEST(Score3d, ViewSelectionDecidesEstimability) {
  EstimatesFile f = Estimates();
  f.views[0] = {0, 3, 4};  // inst 2 has no GT ellipse in view 4
  const Score3d s = ScoreEstimates(f, Scenes());
  EXPECT_EQ(s.per_instance[2].usable_views, 2);
  EXPECT_FALSE(s.per_instance[2].estimable);
  EXPECT_EQ(s.per_instance[3].usable_views, 1);
  EXPECT_EQ(s.estimable, 2);
  EXPECT_EQ(s.failed, 0);
}

TEST(Score3d, NothingEstimatedScoresZero) {
  EstimatesFile f;
  const Score3d s = ScoreEstimates(f, Scenes());
  EXPECT_EQ(s.estimable, 3);
  EXPECT_EQ(s.failed, 3);
  EXPECT_EQ(s.O3D, 0);
  EXPECT_EQ(s.per_instance[0].reason, "no estimate");
  const nlohmann::json m = MetricsJson(s);
  EXPECT_EQ(m["O3D"], 0.0);
  EXPECT_EQ(m["failed"], 3);
}

}  // namespace
}  // namespace occ
