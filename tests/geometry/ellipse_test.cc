// Conversions ellipse <-> conic <-> dual conic and ellipsoid <-> quadric <->
// dual quadric: round trips, incidence of boundary points, duality, canonical
// forms.
#include "geometry/ellipse.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "geometry/ellipsoid.h"
#include "tests/common/random_geometry.h"

namespace occ {
namespace {

// Ellipses equal as sets: same centre and axes, same axis direction modulo pi
// (the direction is meaningless for circles).
void ExpectSameEllipse(const Ellipse& a, const Ellipse& b, double tol) {
  const double scale = std::max(1.0, a.a);
  EXPECT_NEAR(a.cx, b.cx, tol * scale);
  EXPECT_NEAR(a.cy, b.cy, tol * scale);
  EXPECT_NEAR(a.a, b.a, tol * scale);
  EXPECT_NEAR(a.b, b.b, tol * scale);
  if (a.a - a.b > 1e-6 * a.a) {
    EXPECT_NEAR(std::sin(2 * (a.theta - b.theta)), 0, tol * 10);
    EXPECT_GT(std::cos(2 * (a.theta - b.theta)), 0);
  }
}

TEST(Ellipse, CanonicalSwapsAxesAndWrapsAngle) {
  const Ellipse c = Canonical({1, 2, 3, 5, 0.2});
  EXPECT_EQ(c.a, 5);
  EXPECT_EQ(c.b, 3);
  EXPECT_NEAR(c.theta, 0.2 + kPi / 2 - kPi, 1e-15);
  EXPECT_TRUE(IsCanonical(c));
  // -pi/2 is outside the range and maps to +pi/2.
  EXPECT_DOUBLE_EQ(WrapAxisAngle(-kPi / 2), kPi / 2);
  EXPECT_DOUBLE_EQ(WrapAxisAngle(kPi / 2), kPi / 2);
  EXPECT_NEAR(WrapAxisAngle(3 * kPi + 0.1), 0.1, 1e-14);
  EXPECT_NEAR(WrapAxisAngle(-0.1 - 5 * kPi), -0.1, 1e-14);
  EXPECT_FALSE(IsCanonical({0, 0, 1, 2, 0}));
  EXPECT_FALSE(IsCanonical({0, 0, 2, 1, -kPi / 2}));
  EXPECT_FALSE(IsCanonical({0, 0, 2, 0, 0}));
}

TEST(Ellipse, BoundaryPointsLieOnConicAndTangentsOnDualConic) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    const Ellipse e = test::RandomEllipse(rng);
    const Eigen::Matrix3d C = ConicFromEllipse(e);
    const Eigen::Matrix3d D = DualConicFromEllipse(e);
    for (int k = 0; k < 16; ++k) {
      const double t = 2 * kPi * k / 16;
      const Eigen::Vector2d p = PointAt(e, t);
      const Eigen::Vector3d x(p.x(), p.y(), 1);
      EXPECT_NEAR(x.dot(C * x), 0, 1e-9);
      // The tangent line at p: l = C x; it must satisfy l^T C* l = 0.
      const Eigen::Vector3d l = (C * x).normalized();
      EXPECT_NEAR(l.dot(D * l) / D.norm(), 0, 1e-9);
    }
    // The centre is inside (negative), a far point outside.
    const Eigen::Vector3d c(e.cx, e.cy, 1);
    EXPECT_LT(c.dot(C * c), 0);
    const Eigen::Vector3d far(e.cx + 3 * e.a, e.cy + 3 * e.a, 1);
    EXPECT_GT(far.dot(C * far), 0);
    // Duality: C* is proportional to C^-1.
    const Eigen::Matrix3d Ci = C.inverse();
    const double k = D(2, 2) / Ci(2, 2);
    EXPECT_LT((D - k * Ci).norm(), 1e-9 * D.norm());
  }
}

TEST(Ellipse, RoundTripsThroughConicAndDualConic) {
  std::mt19937_64 rng(2);
  for (int trial = 0; trial < 500; ++trial) {
    const Ellipse e = test::RandomEllipse(rng);
    const double scale = (trial % 2 ? -1 : 1) * std::pow(10.0, trial % 7 - 3);
    const auto from_conic = EllipseFromConic(scale * ConicFromEllipse(e));
    const auto from_dual = EllipseFromDualConic(scale * DualConicFromEllipse(e));
    ASSERT_TRUE(from_conic.has_value());
    ASSERT_TRUE(from_dual.has_value());
    EXPECT_TRUE(IsCanonical(*from_conic));
    EXPECT_TRUE(IsCanonical(*from_dual));
    ExpectSameEllipse(e, *from_conic, 1e-9);
    ExpectSameEllipse(e, *from_dual, 1e-9);
  }
}

TEST(Ellipse, NonEllipsesAreRejected) {
  // Hyperbola x^2 - y^2 - 1 = 0, imaginary x^2 + y^2 + 1 = 0, parabola
  // y = x^2, a degenerate pair of lines x^2 = 0, and a non-finite matrix.
  EXPECT_FALSE(EllipseFromConic(Eigen::Vector3d(1, -1, -1).asDiagonal()));
  EXPECT_FALSE(EllipseFromConic(Eigen::Vector3d(1, 1, 1).asDiagonal()));
  Eigen::Matrix3d parabola = Eigen::Matrix3d::Zero();
  parabola(0, 0) = 1;
  parabola(1, 2) = parabola(2, 1) = -0.5;
  EXPECT_FALSE(EllipseFromConic(parabola));
  EXPECT_FALSE(EllipseFromConic(Eigen::Vector3d(1, 0, 0).asDiagonal()));
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(0, 1) = NAN;
  EXPECT_FALSE(EllipseFromConic(nan));
  EXPECT_FALSE(EllipseFromDualConic(nan));
  // Dual of a hyperbola, and a dual conic with a zero (2,2) entry (a conic
  // through the origin's line at infinity: a parabola).
  EXPECT_FALSE(EllipseFromDualConic(Eigen::Vector3d(1, -1, -1).asDiagonal()));
  EXPECT_FALSE(EllipseFromDualConic(Eigen::Vector3d(1, 1, 0).asDiagonal()));
}

TEST(Ellipse, BoundingBoxTouchesTheBoundary) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const Ellipse e = test::RandomEllipse(rng);
    const Eigen::Vector4d box = BoundingBox(e);
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (int k = 0; k < 20000; ++k) {
      const Eigen::Vector2d p = PointAt(e, 2 * kPi * k / 20000);
      xmin = std::min(xmin, p.x());
      xmax = std::max(xmax, p.x());
      ymin = std::min(ymin, p.y());
      ymax = std::max(ymax, p.y());
    }
    // Sampling at 2 pi / 20000 misses the extreme by at most a (dt)^2 / 2.
    const double tol = e.a * 1e-7 + 1e-9;
    EXPECT_NEAR(box[0], xmin, tol);
    EXPECT_NEAR(box[0] + box[2], xmax, tol);
    EXPECT_NEAR(box[1], ymin, tol);
    EXPECT_NEAR(box[1] + box[3], ymax, tol);
  }
}

TEST(Ellipsoid, CanonicalSortsAxesWithRightHandedFrame) {
  Ellipsoid e;
  e.axes = Eigen::Vector3d(1, 3, 2);
  e.R = Eigen::Matrix3d::Identity();
  const Ellipsoid c = Canonical(e);
  EXPECT_EQ(c.axes, Eigen::Vector3d(3, 2, 1));
  EXPECT_TRUE(IsCanonical(c));
  EXPECT_NEAR(std::abs(c.R.col(0).dot(Eigen::Vector3d::UnitY())), 1, 1e-15);
  EXPECT_NEAR(std::abs(c.R.col(1).dot(Eigen::Vector3d::UnitZ())), 1, 1e-15);
  EXPECT_NEAR(c.R.determinant(), 1, 1e-15);
  // Same set of points: shape matrices agree.
  EXPECT_LT((c.ShapeMatrix() - e.ShapeMatrix()).norm(), 1e-12);
}

TEST(Ellipsoid, RoundTripsThroughQuadricAndDualQuadric) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 300; ++trial) {
    const Ellipsoid e = test::RandomEllipsoid(rng);
    const double scale = (trial % 2 ? -1 : 1) * std::pow(10.0, trial % 5 - 2);
    const Eigen::Matrix4d Q = QuadricFromEllipsoid(e);
    const Eigen::Matrix4d D = DualQuadricFromEllipsoid(e);
    // Duality: Q* proportional to Q^-1.
    const Eigen::Matrix4d Qi = Q.inverse();
    EXPECT_LT((D - D(3, 3) / Qi(3, 3) * Qi).norm(), 1e-8 * D.norm());
    // Surface points on the quadric.
    std::normal_distribution<double> N(0, 1);
    for (int k = 0; k < 10; ++k) {
      const Eigen::Vector3d u = Eigen::Vector3d(N(rng), N(rng), N(rng)).normalized();
      const Eigen::Vector3d p = test::SurfacePoint(e, u);
      EXPECT_NEAR(NormalisedRadiusSquared(e, p), 1, 1e-12);
      const Eigen::Vector4d x(p.x(), p.y(), p.z(), 1);
      EXPECT_NEAR(x.dot(Q * x), 0, 1e-9);
    }
    for (const auto& back :
         {EllipsoidFromQuadric(scale * Q), EllipsoidFromDualQuadric(scale * D)}) {
      ASSERT_TRUE(back.has_value());
      EXPECT_TRUE(IsCanonical(*back));
      EXPECT_LT((back->center - e.center).norm(), 1e-9 * e.axes.x());
      EXPECT_LT((back->axes - e.axes).norm(), 1e-9 * e.axes.x());
      EXPECT_LT((back->ShapeMatrix() - e.ShapeMatrix()).norm(), 1e-9 * e.ShapeMatrix().norm());
    }
  }
}

TEST(Ellipsoid, NonEllipsoidsAreRejected) {
  // Hyperboloid, imaginary ellipsoid, degenerate (a plane pair), NaN.
  EXPECT_FALSE(EllipsoidFromQuadric(Eigen::Vector4d(1, 1, -1, -1).asDiagonal()));
  EXPECT_FALSE(EllipsoidFromQuadric(Eigen::Vector4d(1, 1, 1, 1).asDiagonal()));
  EXPECT_FALSE(EllipsoidFromQuadric(Eigen::Vector4d(1, 0, 0, -1).asDiagonal()));
  EXPECT_FALSE(EllipsoidFromDualQuadric(Eigen::Vector4d(1, 1, -1, -1).asDiagonal()));
  EXPECT_FALSE(EllipsoidFromDualQuadric(Eigen::Vector4d(1, 1, 1, 0).asDiagonal()));
  Eigen::Matrix4d nan = Eigen::Matrix4d::Identity();
  nan(3, 3) = NAN;
  EXPECT_FALSE(EllipsoidFromDualQuadric(nan));
  EXPECT_FALSE(EllipsoidFromShape(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 1, -1).asDiagonal()));
}

TEST(Ellipsoid, MajorAxisAngleIgnoresSign) {
  Ellipsoid a, b;
  a.axes = b.axes = Eigen::Vector3d(3, 2, 1);
  b.R = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(MajorAxisAngle(a, b), 0, 1e-15);  // axis flipped: no error
  b.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(MajorAxisAngle(a, b), 0.3, 1e-14);
  b.R = Eigen::AngleAxisd(kPi - 0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(MajorAxisAngle(a, b), 0.3, 1e-14);
  b.R = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(MajorAxisAngle(a, b), kPi / 2, 1e-14);
}

}  // namespace
}  // namespace occ
