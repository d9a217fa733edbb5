// 2D MVEE against analytic cases: a rectangle's corners, an equilateral
// triangle, an affine image of a regular polygon; containment and local
// minimality on random clouds; degenerate input.
#include "geometry/mvee2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "util/error.h"

namespace occ {
namespace {

using V = Eigen::Vector2d;

TEST(Mvee2d, RectangleCornersGiveAxesOverSqrt2) {
  // Full widths 8 and 4: semi-axes 8/sqrt2 and 4/sqrt2 (the rectangle's
  // corners are the image of the square's, whose MVEE is its circumcircle).
  std::vector<V> pts = {{-1, 3}, {7, 3}, {7, 7}, {-1, 7}, {3, 5}, {1, 4}};
  const Mvee2dResult r = ComputeMvee2d(pts);
  EXPECT_EQ(r.hull_vertices, 4);
  EXPECT_NEAR(r.ellipse.cx, 3, 1e-5);
  EXPECT_NEAR(r.ellipse.cy, 5, 1e-5);
  EXPECT_NEAR(r.ellipse.a, 8 / std::sqrt(2.0), 1e-5);
  EXPECT_NEAR(r.ellipse.b, 4 / std::sqrt(2.0), 1e-5);
  EXPECT_NEAR(r.ellipse.theta, 0, 1e-5);
}

TEST(Mvee2d, EquilateralTriangleGivesCircumcircle) {
  const double R = 10;
  std::vector<V> pts;
  for (int k = 0; k < 3; ++k) {
    const double t = 0.3 + 2 * kPi * k / 3;
    pts.push_back(V(5 + R * std::cos(t), -2 + R * std::sin(t)));
  }
  const Ellipse e = ComputeMvee2d(pts).ellipse;
  EXPECT_NEAR(e.a, R, 1e-5 * R);
  EXPECT_NEAR(e.b, R, 1e-5 * R);
  EXPECT_NEAR(e.cx, 5, 1e-5);
  EXPECT_NEAR(e.cy, -2, 1e-5);
}

TEST(Mvee2d, AffineImageOfRegularPolygonIsItsEllipse) {
  const Ellipse truth{120, 80, 40, 12, 0.7};
  std::vector<V> pts;
  for (int k = 0; k < 48; ++k) pts.push_back(PointAt(truth, 2 * kPi * k / 48));
  pts.push_back(truth.center());
  const Ellipse e = ComputeMvee2d(pts).ellipse;
  EXPECT_NEAR(e.cx, truth.cx, 1e-4);
  EXPECT_NEAR(e.cy, truth.cy, 1e-4);
  EXPECT_NEAR(e.a, truth.a, 1e-4 * truth.a);
  EXPECT_NEAR(e.b, truth.b, 1e-4 * truth.a);
  EXPECT_NEAR(e.theta, truth.theta, 1e-5);
}

TEST(Mvee2d, RandomCloudsAreEnclosedAndLocallyMinimal) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> N(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<V> pts;
    const int n = 5 + trial * 7;
    for (int i = 0; i < n; ++i) pts.push_back(V(30 * N(rng), 10 * N(rng)));
    const Ellipse e = ComputeMvee2d(pts).ellipse;
    ASSERT_TRUE(IsCanonical(e));
    for (const V& p : pts) EXPECT_LE(ImplicitValue(e, p), 0);
    // Any perturbed ellipse, grown about its centre until it encloses the
    // points, has at least the MVEE's area (within the tolerance).
    for (int k = 0; k < 50; ++k) {
      Ellipse f = e;
      f.cx += 0.5 * N(rng);
      f.cy += 0.5 * N(rng);
      f.a *= std::exp(0.05 * N(rng));
      f.b *= std::exp(0.05 * N(rng));
      f.theta += 0.05 * N(rng);
      double worst = -1;
      for (const V& p : pts) worst = std::max(worst, ImplicitValue(f, p));
      EXPECT_GE(f.area() * (1 + worst), e.area() * (1 - 2e-6));
    }
  }
}

TEST(Mvee2d, HullDropsInteriorCollinearAndDuplicatePoints) {
  std::vector<V> pts = {{0, 0}, {2, 0}, {4, 0}, {4, 4}, {0, 4}, {2, 2}, {0, 0}, {4, 2}};
  const std::vector<int> hull = ConvexHull2d(pts);
  EXPECT_EQ(hull.size(), 4u);
  for (int i : hull) EXPECT_TRUE(i == 0 || i == 2 || i == 3 || i == 4);
}

TEST(Mvee2d, DegenerateInputIsBadInput) {
  std::vector<V> line = {{0, 0}, {1, 1}, {2, 2}, {5, 5}};
  try {
    ComputeMvee2d(line);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.field(), "points");
  }
  std::vector<V> nan = {{0, 0}, {1, 0}, {0, NAN}};
  EXPECT_THROW(ComputeMvee2d(nan), Error);
  EXPECT_THROW(ComputeMvee2d({}), Error);
}

}  // namespace
}  // namespace occ
