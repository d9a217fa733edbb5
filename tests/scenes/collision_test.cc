// The overlap tests layouts rely on, against independent truth.
#include "scenes/collision.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "scenes/layout.h"
#include "tests/scenes/separation.h"
#include "util/random.h"

namespace occ {
namespace {

TEST(Collision, EllipsoidOverlapAgreesWithTheAlgebraicCondition) {
  Rng rng(99);
  int separated = 0, overlapping = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Ellipsoid e[2];
    for (Ellipsoid& x : e) {
      x.center = Eigen::Vector3d(rng.Uniform(-3, 3), rng.Uniform(-3, 3), rng.Uniform(-3, 3));
      x.axes = Eigen::Vector3d(rng.Uniform(0.1, 3), rng.Uniform(0.1, 3), rng.Uniform(0.1, 3));
      x.R = RandomRotation(&rng);
      x = Canonical(x);
    }
    const double s = EllipsoidSeparation(e[0], e[1]);
    if (std::abs(s - 1) < 1e-6) continue;  // tangent: either answer
    const bool truth = AlgebraicallySeparated(e[0], e[1]);
    EXPECT_EQ(s > 1, truth) << trial << " s=" << s;
    EXPECT_EQ(EllipsoidsOverlap(e[0], e[1]), !truth) << trial;
    // Scaled by s about their centres they touch: just apart, just overlapping.
    Ellipsoid big[2] = {e[0], e[1]}, small[2] = {e[0], e[1]};
    for (int k = 0; k < 2; ++k) {
      big[k].axes *= s * (1 + 1e-5);
      small[k].axes *= s * (1 - 1e-5);
    }
    if (s > 1e-3) {
      EXPECT_FALSE(AlgebraicallySeparated(big[0], big[1])) << trial;
      EXPECT_TRUE(AlgebraicallySeparated(small[0], small[1])) << trial;
    }
    (truth ? separated : overlapping) += 1;
  }
  EXPECT_GT(separated, 300);
  EXPECT_GT(overlapping, 300);
}

TEST(Collision, TriangleEllipsoidAgreesWithDenseSampling) {
  Rng rng(5);
  for (int trial = 0; trial < 400; ++trial) {
    Ellipsoid e;
    e.axes = Eigen::Vector3d(2, 1, 0.5);
    e.R = RandomRotation(&rng);
    Eigen::Vector3d p[3];
    for (Eigen::Vector3d& x : p)
      x = Eigen::Vector3d(rng.Uniform(-3, 3), rng.Uniform(-3, 3), rng.Uniform(-3, 3));
    double inside = INFINITY;
    const int n = 200;
    for (int a = 0; a <= n; ++a)
      for (int b = 0; a + b <= n; ++b)
        inside = std::min(
            inside, NormalisedRadiusSquared(e, (a * p[0] + b * p[1] + (n - a - b) * p[2]) / n));
    if (std::abs(inside - 1) < 0.05) continue;  // sampling too coarse to tell
    EXPECT_EQ(TriangleMeetsEllipsoid(e, p[0], p[1], p[2]), inside < 1) << trial;
  }
}

TEST(Collision, HullAndPolygonSeparation) {
  Rng rng(3);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 300; ++i) pts.emplace_back(rng.Normal(), rng.Normal());
  const std::vector<Eigen::Vector2d> h = ConvexHull2d(pts);
  ASSERT_GE(h.size(), 3u);
  for (size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d e = h[(i + 1) % h.size()] - h[i];
    for (const Eigen::Vector2d& q : pts)
      EXPECT_GE(e.x() * (q - h[i]).y() - e.y() * (q - h[i]).x(), -1e-12);
  }
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  std::vector<Eigen::Vector2d> moved = square;
  for (Eigen::Vector2d& v : moved) v += Eigen::Vector2d(1.5, 0.2);
  EXPECT_TRUE(PolygonsSeparated(square, moved, 0.49));
  EXPECT_FALSE(PolygonsSeparated(square, moved, 0.51));
  for (Eigen::Vector2d& v : moved) v -= Eigen::Vector2d(0.6, 0);
  EXPECT_FALSE(PolygonsSeparated(square, moved, 0));
}

}  // namespace
}  // namespace occ
