// Projection of ellipsoids: the projected ellipse against independently
// computed outlines, and the visibility cases where no ellipse exists.
#include "geometry/projection.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "scenes/trajectory.h"
#include "tests/common/random_geometry.h"

namespace occ {
namespace {

// A camera at eye looking at target: the library's (scenes/trajectory.h),
// with non-square pixels.
Camera CameraAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  return LookAt(eye, target, Intrinsics(600, 610, 320, 240));
}

// Monotone-chain convex hull (indices), for the sampled outline.
std::vector<Eigen::Vector2d> Hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

TEST(Projection, OutlineEqualsHullOfProjectedSurfacePoints) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> N(0, 1);
  for (int trial = 0; trial < 30; ++trial) {
    const Ellipsoid e = test::RandomEllipsoid(rng);
    const Eigen::Vector3d eye =
        e.center + Eigen::Vector3d(N(rng), N(rng), N(rng)).normalized() * (3 * e.axes.x() + 200);
    const Camera cam = CameraAt(eye, e.center);
    const Projection proj = ProjectEllipsoid(e, cam);
    ASSERT_EQ(proj.status, ProjectionStatus::kEllipse);
    const Ellipse& im = *proj.ellipse;
    std::vector<Eigen::Vector2d> pts;
    const int n = 400;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j < 2 * n; ++j) {
        const double th = kPi * i / n, ph = kPi * j / n;
        const Eigen::Vector3d u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                                std::cos(th));
        pts.push_back(cam.Project(test::SurfacePoint(e, u)));
      }
    }
    // Every projected point inside, every hull point on the boundary (the
    // sampling misses the outline by at most O(h^2) of its size).
    double worst_inside = -1, worst_hull = 0;
    for (const auto& p : pts) worst_inside = std::max(worst_inside, ImplicitValue(im, p));
    for (const auto& p : Hull(pts))
      worst_hull = std::max(worst_hull, std::abs(ImplicitValue(im, p)));
    EXPECT_LT(worst_inside, 1e-9);
    EXPECT_LT(worst_hull, 2e-4);
  }
}

TEST(Projection, ExactContourGeneratorLiesOnTheEllipse) {
  // In the ellipsoid's normalised frame (the unit sphere), the camera centre
  // c' sees the sphere's outline along the circle {y : |y| = 1, y . c' = 1}.
  // Those points, mapped back and projected, are exact outline points.
  std::mt19937_64 rng(12);
  std::normal_distribution<double> N(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const Ellipsoid e = test::RandomEllipsoid(rng);
    const Eigen::Vector3d eye =
        e.center + Eigen::Vector3d(N(rng), N(rng), N(rng)).normalized() * (1.5 * e.axes.x() + 50);
    // Look somewhat off-centre so the ellipse is not centred in the image.
    const Camera cam = CameraAt(eye, e.center + Eigen::Vector3d(N(rng), N(rng), N(rng)) * 5);
    const Projection proj = ProjectEllipsoid(e, cam);
    if (proj.status != ProjectionStatus::kEllipse) continue;
    const Eigen::Vector3d c = (e.R.transpose() * (eye - e.center)).cwiseQuotient(e.axes);
    ASSERT_GT(c.norm(), 1);
    const Eigen::Vector3d n = c.normalized();
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    const double d = 1 / c.norm(), r = std::sqrt(1 - d * d);
    for (int k = 0; k < 36; ++k) {
      const double t = 2 * kPi * k / 36;
      const Eigen::Vector3d y = d * n + r * (std::cos(t) * u + std::sin(t) * v);
      const Eigen::Vector3d x = test::SurfacePoint(e, y);
      EXPECT_NEAR(ImplicitValue(*proj.ellipse, cam.Project(x)), 0, 1e-8);
    }
  }
}

TEST(Projection, DepthRangeIsTheEllipsoidsExtentAlongTheAxis) {
  Ellipsoid e;
  e.center = Eigen::Vector3d(0, 0, 500);
  e.axes = Eigen::Vector3d(40, 30, 20);
  e.R = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Camera cam;  // at the origin looking along +z
  const Projection p = ProjectEllipsoid(Canonical(e), cam);
  // The 40 mm axis now points along z.
  EXPECT_NEAR(p.near_depth, 460, 1e-9);
  EXPECT_NEAR(p.far_depth, 540, 1e-9);
  ASSERT_EQ(p.status, ProjectionStatus::kEllipse);
  // A sphere on the axis projects to a circle of radius f r / sqrt(d^2 - r^2).
  Ellipsoid s;
  s.center = Eigen::Vector3d(0, 0, 1000);
  s.axes = Eigen::Vector3d::Constant(100);
  cam.K << 500, 0, 0, 0, 500, 0, 0, 0, 1;
  const Projection ps = ProjectEllipsoid(s, cam);
  ASSERT_EQ(ps.status, ProjectionStatus::kEllipse);
  const double expect = 500 * 100 / std::sqrt(1000.0 * 1000 - 100 * 100);
  EXPECT_NEAR(ps.ellipse->a, expect, 1e-9);
  EXPECT_NEAR(ps.ellipse->b, expect, 1e-9);
  EXPECT_NEAR(ps.ellipse->cx, 0, 1e-9);
}

TEST(Projection, NoPhantomEllipseBehindTheCamera) {
  Camera cam;
  cam.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  Ellipsoid e;
  e.axes = Eigen::Vector3d(50, 40, 30);
  e.center = Eigen::Vector3d(30, -20, -800);
  // The algebra alone yields a valid-looking ellipse for it...
  const auto phantom =
      EllipseFromDualConic(ProjectDualQuadric(DualQuadricFromEllipsoid(e), cam.P()));
  EXPECT_TRUE(phantom.has_value());
  // ...but the projection reports it behind the camera.
  const Projection p = ProjectEllipsoid(e, cam);
  EXPECT_EQ(p.status, ProjectionStatus::kBehindCamera);
  EXPECT_FALSE(p.ellipse.has_value());
}

TEST(Projection, CrossingThePrincipalPlaneOrHoldingTheCameraIsNoEllipse) {
  Camera cam;
  Ellipsoid e;
  e.axes = Eigen::Vector3d(50, 40, 30);
  e.center = Eigen::Vector3d(200, 0, 10);  // straddles z = 0, off to the side
  Projection p = ProjectEllipsoid(e, cam);
  EXPECT_EQ(p.status, ProjectionStatus::kCrossesPrincipalPlane);
  EXPECT_FALSE(p.ellipse.has_value());
  e.center = Eigen::Vector3d(10, 5, 20);  // holds the camera centre
  p = ProjectEllipsoid(e, cam);
  EXPECT_EQ(p.status, ProjectionStatus::kContainsCamera);
  EXPECT_FALSE(p.ellipse.has_value());
  // Touching the principal plane is not wholly in front either.
  e.center = Eigen::Vector3d(0, 0, 30);
  e.R = Eigen::Matrix3d::Identity();
  e.axes = Eigen::Vector3d(50, 40, 30);
  EXPECT_NE(ProjectEllipsoid(e, cam).status, ProjectionStatus::kEllipse);
  // Just in front: an ellipse.
  e.center = Eigen::Vector3d(0, 0, 30.001);
  EXPECT_EQ(ProjectEllipsoid(e, cam).status, ProjectionStatus::kEllipse);
}

}  // namespace
}  // namespace occ
