// Intrinsics, look-at cameras and the orbit and hemisphere sequences.
#include "scenes/trajectory.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "util/error.h"

namespace occ {
namespace {

constexpr double kPiT = 3.14159265358979323846;

void ExpectProperRotation(const Eigen::Matrix3d& R) {
  EXPECT_TRUE((R * R.transpose()).isIdentity(1e-12));
  EXPECT_NEAR(R.determinant(), 1, 1e-12);
}

double Azimuth(const Eigen::Vector3d& d) { return std::atan2(d.y(), d.x()); }

TEST(Trajectory, FovIntrinsicsPutTheEdgeRayOnTheImageEdge) {
  const Eigen::Matrix3d K = IntrinsicsFromFov(640, 480, 1.0);
  // A ray at hfov / 2 from the axis in the x-z plane meets the right edge of
  // the last pixel column, u = width - 0.5.
  const Eigen::Vector3d x(std::tan(0.5), 0, 1);
  const Eigen::Vector3d p = K * x;
  EXPECT_NEAR(p.x() / p.z(), 639.5, 1e-9);
  EXPECT_NEAR((K * Eigen::Vector3d(-std::tan(0.5), 0, 1)).x(), -0.5, 1e-9);
  EXPECT_NEAR(K(1, 2), 239.5, 0);
  EXPECT_EQ(K(0, 0), K(1, 1));
  EXPECT_THROW(IntrinsicsFromFov(0, 480, 1.0), Error);
  EXPECT_THROW(IntrinsicsFromFov(640, 480, kPiT), Error);
}

TEST(Trajectory, LookAtPutsTheTargetOnThePrincipalPointUpright) {
  const Eigen::Matrix3d K = Intrinsics(500, 510, 320.5, 240.25);
  const Eigen::Vector3d target(10, -20, 30);
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(400, 100, 300), Eigen::Vector3d(-50, 0, -80),
                                     Eigen::Vector3d(10, -20, 500), Eigen::Vector3d(0, 300, 30)}) {
    const Camera c = LookAt(eye, target, K);
    ExpectProperRotation(c.R_w2c);
    EXPECT_TRUE(c.Centre().isApprox(eye, 1e-12));
    const Eigen::Vector2d uv = c.Project(target);
    EXPECT_NEAR(uv.x(), 320.5, 1e-9);
    EXPECT_NEAR(uv.y(), 240.25, 1e-9);
    EXPECT_GT(c.ToCamera(target).z(), 0);
    EXPECT_NEAR(c.R_w2c(0, 2), 0, 1e-12);  // x_c horizontal: no roll
    if (std::abs((target - eye).normalized().z()) < 0.99) {
      // World up is image up: a point above the target has a smaller v.
      EXPECT_LT(c.Project(target + Eigen::Vector3d(0, 0, 1)).y(), uv.y());
    }
  }
  EXPECT_THROW(LookAt(target, target, K), Error);
}

TEST(Trajectory, RollTurnsTheImageFromUTowardsV) {
  const Eigen::Matrix3d K = Intrinsics(500, 500, 100, 100);
  const Eigen::Vector3d eye(500, 0, 0), target(0, 0, 0);
  const Camera c0 = LookAt(eye, target, K), c1 = LookAt(eye, target, K, 0.1);
  ExpectProperRotation(c1.R_w2c);
  EXPECT_NEAR(c1.Project(target).x(), 100, 1e-9);
  // A point to the right (+u) moves down (+v) by the roll angle.
  const Eigen::Vector3d right = target + 10 * c0.R_w2c.row(0).transpose();
  const Eigen::Vector2d d = c1.Project(right) - c1.Project(target);
  EXPECT_NEAR(std::atan2(d.y(), d.x()), 0.1, 1e-9);
}

TEST(Trajectory, OrbitViewsLieOnTheCircleInOrder) {
  OrbitParams p;
  p.target = Eigen::Vector3d(5, 6, 7);
  p.radius_mm = 700;
  p.elevation_rad = 0.4;
  p.views = 24;
  p.start_azimuth_rad = 0.3;
  const Eigen::Matrix3d K = IntrinsicsFromFov(320, 240, 0.9);
  Rng rng(1);
  const std::vector<Camera> cams = OrbitTrajectory(p, K, &rng);
  ASSERT_EQ(cams.size(), 24u);
  for (size_t k = 0; k < cams.size(); ++k) {
    const Eigen::Vector3d d = cams[k].Centre() - p.target;
    EXPECT_NEAR(d.norm(), 700, 1e-9);
    EXPECT_NEAR(std::asin(d.z() / d.norm()), 0.4, 1e-12);
    const double expected = 0.3 + 2 * kPiT * k / 24;
    EXPECT_NEAR(std::remainder(Azimuth(d) - expected, 2 * kPiT), 0, 1e-12);
    ExpectProperRotation(cams[k].R_w2c);
    const Eigen::Vector2d uv = cams[k].Project(p.target);
    EXPECT_NEAR(uv.x(), K(0, 2), 1e-9);
    EXPECT_NEAR(uv.y(), K(1, 2), 1e-9);
  }
  // A partial arc includes both ends.
  p.arc_rad = kPiT / 2;
  p.views = 5;
  const std::vector<Camera> arc = OrbitTrajectory(p, K, &rng);
  EXPECT_NEAR(Azimuth(arc.back().Centre() - p.target), 0.3 + kPiT / 2, 1e-12);
  p.views = 0;
  EXPECT_THROW(OrbitTrajectory(p, K, &rng), Error);
}

TEST(Trajectory, HemisphereCoversTheCapOrderedByAzimuth) {
  HemisphereParams p;
  p.radius_mm = 600;
  p.min_elevation_rad = 0.3;
  p.max_elevation_rad = 1.3;
  p.views = 50;
  Rng rng(2);
  const std::vector<Camera> cams = HemisphereTrajectory(p, IntrinsicsFromFov(200, 200, 1.0), &rng);
  ASSERT_EQ(cams.size(), 50u);
  double last = -1, lo = 10, hi = -10;
  for (const Camera& c : cams) {
    const Eigen::Vector3d d = c.Centre() - p.target;
    EXPECT_NEAR(d.norm(), 600, 1e-9);
    const double el = std::asin(d.z() / d.norm());
    EXPECT_GE(el, 0.3);
    EXPECT_LE(el, 1.3);
    lo = std::min(lo, el);
    hi = std::max(hi, el);
    double az = Azimuth(d);
    if (az < 0) az += 2 * kPiT;
    EXPECT_GT(az, last - 1e-9);
    last = az;
    ExpectProperRotation(c.R_w2c);
  }
  EXPECT_LT(lo, 0.4);  // spread over the whole cap
  EXPECT_GT(hi, 1.2);
}

TEST(Trajectory, RandomHemisphereViewsSpreadOverTheCapByArea) {
  HemisphereParams p;
  p.target = Eigen::Vector3d(10, -20, 30);
  p.radius_mm = 550;
  p.min_elevation_rad = 0.1;
  p.max_elevation_rad = 1.0;
  const Eigen::Matrix3d K = IntrinsicsFromFov(200, 200, 1.0);
  Rng rng(4);
  const int n = 4000;
  int upper = 0;  // views above the elevation that halves the cap's area
  const double s_mid = 0.5 * (std::sin(0.1) + std::sin(1.0));
  double az_sum_c = 0, az_sum_s = 0;
  for (int i = 0; i < n; ++i) {
    const Camera c = RandomHemisphereView(p, K, &rng);
    const Eigen::Vector3d d = c.Centre() - p.target;
    EXPECT_NEAR(d.norm(), 550, 1e-9);
    const double el = std::asin(d.z() / d.norm());
    EXPECT_GE(el, 0.1 - 1e-12);
    EXPECT_LE(el, 1.0 + 1e-12);
    upper += std::sin(el) > s_mid;
    az_sum_c += std::cos(Azimuth(d));
    az_sum_s += std::sin(Azimuth(d));
    ExpectProperRotation(c.R_w2c);
    // Aimed at the target: it projects to the principal point.
    const Eigen::Vector3d x = c.R_w2c * p.target + c.t_w2c;
    EXPECT_NEAR(x.x() / x.z(), 0, 1e-9);
    EXPECT_NEAR(x.y() / x.z(), 0, 1e-9);
  }
  // Equal areas get equal shares (binomial sd 32 of 2000), azimuth uniform.
  EXPECT_NEAR(upper, n / 2, 4 * 32);
  EXPECT_LT(std::hypot(az_sum_c, az_sum_s), 4 * std::sqrt(n / 2.0));
  // The same seed gives the same view; bad params throw as the trajectory's.
  Rng r1(9), r2(9);
  EXPECT_EQ(RandomHemisphereView(p, K, &r1).t_w2c, RandomHemisphereView(p, K, &r2).t_w2c);
  p.max_elevation_rad = 2.0;
  EXPECT_THROW(RandomHemisphereView(p, K, &r1), Error);
}

TEST(Trajectory, JitterIsReproducibleAndBounded) {
  OrbitParams p;
  p.radius_mm = 500;
  p.views = 30;
  p.jitter.position_mm = 5;
  p.jitter.elevation_rad = 0.02;
  p.jitter.look_at_mm = 3;
  p.jitter.roll_rad = 0.01;
  const Eigen::Matrix3d K = IntrinsicsFromFov(320, 240, 0.9);
  Rng a(DeriveSeed(4, 0, 0, Purpose::kCamera)), b(DeriveSeed(4, 0, 0, Purpose::kCamera));
  Rng c(DeriveSeed(4, 1, 0, Purpose::kCamera));
  const auto ca = OrbitTrajectory(p, K, &a), cb = OrbitTrajectory(p, K, &b),
             cc = OrbitTrajectory(p, K, &c);
  bool moved = false;
  for (size_t k = 0; k < ca.size(); ++k) {
    EXPECT_EQ(ca[k].R_w2c, cb[k].R_w2c);
    EXPECT_EQ(ca[k].t_w2c, cb[k].t_w2c);
    moved |= ca[k].t_w2c != cc[k].t_w2c;
    ExpectProperRotation(ca[k].R_w2c);
    // Near the principal point: jitter of a few mm at 500 mm.
    const Eigen::Vector2d uv = ca[k].Project(p.target);
    EXPECT_LT((uv - Eigen::Vector2d(K(0, 2), K(1, 2))).norm(), 30);
  }
  EXPECT_TRUE(moved);
}

TEST(Trajectory, CameraInsideAnEllipsoidIsFound) {
  std::vector<Ellipsoid> e(3);
  e[0].center = Eigen::Vector3d(100, 0, 0);
  e[1].center = Eigen::Vector3d(0, 0, 50);
  e[1].axes = Eigen::Vector3d(30, 20, 10);
  e[2].center = Eigen::Vector3d(0, 0, 50);
  const Eigen::Matrix3d K = Intrinsics(100, 100, 50, 50);
  const Camera inside = LookAt(Eigen::Vector3d(25, 0, 50), Eigen::Vector3d::Zero(), K);
  ASSERT_TRUE(CameraInsideEllipsoid(inside, e).has_value());
  EXPECT_EQ(*CameraInsideEllipsoid(inside, e), 1u);
  const Camera outside = LookAt(Eigen::Vector3d(25, 0, 61), Eigen::Vector3d::Zero(), K);
  EXPECT_FALSE(CameraInsideEllipsoid(outside, e).has_value());
}

}  // namespace
}  // namespace occ
