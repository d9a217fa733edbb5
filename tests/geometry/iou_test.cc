// Ellipse and ellipsoid IoU against independent truths: closed forms,
// affine invariance, Monte Carlo, and a proven quadrature bracket.
#include "geometry/iou.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "tests/common/random_geometry.h"

namespace occ {
namespace {

using test::RandomRotation;
using test::Uniform;  // portable, unlike std distributions

double IoUFrom(double inter, double v1, double v2) { return inter / (v1 + v2 - inter); }

// Two ellipses of varied sizes, aspects and angles, the centre of the
// second inside the first (each draw in its own statement: the order in
// which function arguments are evaluated is unspecified).
std::pair<Ellipse, Ellipse> RandomPair(std::mt19937_64& rng) {
  Ellipse e[2];
  for (Ellipse& x : e) {
    x.a = 5 + 95 * Uniform(rng);
    x.b = x.a * (0.05 + 0.95 * Uniform(rng));
    x.theta = kPi * (Uniform(rng) - 0.5);
  }
  e[0].cx = 300 + 40 * Uniform(rng);
  e[0].cy = 200 + 40 * Uniform(rng);
  const double u = 0.99 * (2 * Uniform(rng) - 1);  // along the a axis
  e[1].cx = e[0].cx + u * e[0].a * std::cos(e[0].theta);
  e[1].cy = e[0].cy + u * e[0].a * std::sin(e[0].theta);
  return {e[0], e[1]};
}

// Lens of two circles, radii r1, r2, centres d apart, |r1 - r2| < d <
// r1 + r2: one segment of each, half-angles a1, a2 at the centres (law of
// cosines), each of area r^2 (a - sin a cos a).
double LensArea(double r1, double r2, double d) {
  const double a1 = std::acos((d * d + r1 * r1 - r2 * r2) / (2 * d * r1));
  const double a2 = std::acos((d * d + r2 * r2 - r1 * r1) / (2 * d * r2));
  return r1 * r1 * (a1 - 0.5 * std::sin(2 * a1)) + r2 * r2 * (a2 - 0.5 * std::sin(2 * a2));
}

double HalfWidth(const Ellipse& e) {  // half the bounding box width
  const double c = std::cos(e.theta), s = std::sin(e.theta);
  return std::sqrt(e.a * e.a * c * c + e.b * e.b * s * s);
}

// Length of the vertical chord at x shared by two ellipses. With
// X = x - cx, Y = y - cy an ellipse is A Y^2 + B Y + C <= 0.
double ChordLength(const Ellipse& e1, const Ellipse& e2, double x) {
  double lo = -1e300, hi = 1e300;
  for (const Ellipse* e : {&e1, &e2}) {
    const double c = std::cos(e->theta), s = std::sin(e->theta);
    const double ia = 1 / (e->a * e->a), ib = 1 / (e->b * e->b);
    const double X = x - e->cx, A = s * s * ia + c * c * ib;
    const double B = 2 * X * s * c * (ia - ib);
    const double disc = B * B - 4 * A * (X * X * (c * c * ia + s * s * ib) - 1);
    if (disc <= 0) return 0;
    lo = std::max(lo, e->cy + (-B - std::sqrt(disc)) / (2 * A));
    hi = std::min(hi, e->cy + (-B + std::sqrt(disc)) / (2 * A));
  }
  return std::max(0.0, hi - lo);
}

// A proven bracket of the intersection area. Its chord length L(x) is
// concave on its support, an interval (min of the upper boundaries, concave,
// less max of the lower ones, convex). On a cell with L > 0 at both ends the
// trapezoid is below the integral and the midpoint rule above (a tangent at
// the midpoint). A cell where the support ends adds >= 0 and at most
// h (L1 + max(0, L1 - L2)), L1 and L2 the next two nodes inwards: a concave
// function lies below its secant beyond the secant's ends.
struct Bracket {
  double lower = 0, upper = 0;
  int positive_nodes = 0;
};

Bracket ChordBracket(const Ellipse& e1, const Ellipse& e2, int n) {
  Bracket br;
  const double x0 = std::max(e1.cx - HalfWidth(e1), e2.cx - HalfWidth(e2));
  const double x1 = std::min(e1.cx + HalfWidth(e1), e2.cx + HalfWidth(e2));
  if (!(x1 > x0)) return br;
  const double h = (x1 - x0) / n;
  std::vector<double> L(n + 1);
  for (int k = 0; k <= n; ++k) {
    L[k] = ChordLength(e1, e2, x0 + k * h);
    br.positive_nodes += L[k] > 0;
  }
  for (int k = 0; k < n; ++k) {
    if (L[k] > 0 && L[k + 1] > 0) {
      br.lower += 0.5 * h * (L[k] + L[k + 1]);
      br.upper += h * ChordLength(e1, e2, x0 + (k + 0.5) * h);
    } else if (L[k] > 0 || L[k + 1] > 0) {
      const double l1 = L[k] > 0 ? L[k] : L[k + 1];
      const int next = L[k] > 0 ? k - 1 : k + 2;
      const double l2 = next >= 0 && next <= n ? L[next] : 0;
      br.upper += h * (l1 + std::max(0.0, l1 - l2));
    }
  }
  return br;
}

bool Inside(const Ellipse& e, double x, double y) {
  const double c = std::cos(e.theta), s = std::sin(e.theta);
  const double u = (c * (x - e.cx) + s * (y - e.cy)) / e.a;
  const double v = (-s * (x - e.cx) + c * (y - e.cy)) / e.b;
  return u * u + v * v <= 1;
}

TEST(EllipseIoU, ConcentricIdenticalDisjointNested) {
  const Ellipse small{10, -4, 3, 3, 0.7}, big{10, -4, 5, 5, -1.2};
  EXPECT_NEAR(EllipseIoU(small, big), 9.0 / 25.0, 1e-14);
  EXPECT_NEAR(EllipseIntersectionArea(big, small), kPi * 9, 1e-12);
  std::mt19937_64 rng(1);
  for (int i = 0; i < 20; ++i) {  // the same ellipse in three forms
    const Ellipse e = RandomPair(rng).first;
    const Ellipse swapped{e.cx, e.cy, e.b, e.a, e.theta + kPi / 2};
    const Ellipse turned{e.cx, e.cy, e.a, e.b, e.theta - kPi};
    EXPECT_NEAR(EllipseIoU(e, e), 1, 1e-12);
    EXPECT_NEAR(EllipseIoU(e, swapped), 1, 1e-12);
    EXPECT_NEAR(EllipseIoU(turned, e), 1, 1e-12);
  }
  const Ellipse e1{0, 0, 10, 2, 0.3};
  EXPECT_EQ(EllipseIoU(e1, Ellipse{0, 30, 10, 2, 0.3}), 0);
  // Overlapping bounding boxes, yet disjoint: parallel thin ellipses.
  EXPECT_EQ(EllipseIoU(Ellipse{0, 0, 10, 1, kPi / 4}, Ellipse{3, -3, 10, 1, kPi / 4}), 0);
  // Nested: points of the inner one lie within |(0.3, 0.1)| + 1.5 < 2 = b of
  // e1's centre.
  const Ellipse inner{0.3, 0.1, 1.5, 0.5, -1.0};
  EXPECT_NEAR(EllipseIoU(e1, inner), (1.5 * 0.5) / (10 * 2.0), 1e-14);
}

// The intersection of x^2/a^2 + y^2/b^2 <= 1 and x^2/b^2 + y^2/a^2 <= 1,
// a > b: the boundaries cross where x^2 = y^2, on the diagonals, so the area
// is 8 times the sector 0 <= phi <= pi/4 (polar angle) of the second
// ellipse, semi-axes p = b along x, q = a along y. (X, Y) -> (p X, q Y) maps
// the unit disc onto it and a polar angle psi to phi, tan phi = (q/p) tan
// psi; the disc sector up to psi has area psi / 2, so the ellipse sector up
// to phi has p q atan((p/q) tan phi) / 2 = a b atan(b/a) / 2 at phi = pi/4.
// Area: 4 a b atan(b/a) (pi a^2 when a = b).
TEST(EllipseIoU, CoaxialSwappedAxes) {
  const double a = 5;
  for (const double b : {0.01, 0.5, 2.0, 4.999}) {
    const double inter = 4 * a * b * std::atan(b / a);
    for (const double turn : {0.0, 0.4, -1.3}) {
      const double cx = 100 * std::cos(turn), cy = 100 * std::sin(turn);
      const Ellipse e1{cx, cy, a, b, turn}, e2{cx, cy, a, b, turn + kPi / 2};
      EXPECT_NEAR(EllipseIntersectionArea(e1, e2), inter, 1e-11 * a * a);
      EXPECT_NEAR(EllipseIoU(e1, e2), IoUFrom(inter, kPi * a * b, kPi * a * b), 1e-12);
    }
  }
}

TEST(EllipseIoU, CircleLensAndTangency) {
  const double r1 = 2, r2 = 3;
  for (const double d : {1.01, 1.5, 2.0, 4.0, 4.9, 4.999}) {
    const Ellipse c1{1, 2, r1, r1, 0.2}, c2{1 + d * 0.6, 2 - d * 0.8, r2, r2, 1.1};
    EXPECT_NEAR(EllipseIntersectionArea(c1, c2), LensArea(r1, r2, d), 1e-11);
  }
  const Ellipse c1{0, 0, r1, r1, 0};
  EXPECT_NEAR(EllipseIoU(c1, Ellipse{5, 0, r2, r2, 0}), 0, 1e-12);
  EXPECT_NEAR(EllipseIoU(c1, Ellipse{-0.6, 0.8, r2, r2, 0}), 4.0 / 9, 1e-12);
  for (const double eps : {1e-9, 1e-6, 1e-3}) {  // nearly tangent
    EXPECT_NEAR(EllipseIntersectionArea(c1, Ellipse{5 - eps, 0, r2, r2, 0}),
                LensArea(r1, r2, 5 - eps), 1e-11);
    EXPECT_NEAR(EllipseIntersectionArea(c1, Ellipse{0, 1 + eps, r2, r2, 0}),
                LensArea(r1, r2, 1 + eps), 1e-11);
  }
  // An ellipse and circles touching it at its vertex, inside (radius below
  // the curvature radius b^2 / a there) and outside.
  const double a = 6, b = 1.5, th = 0.3, r = 0.3;
  const Ellipse e{3, 4, a, b, th};
  for (const double sign : {-1.0, 1.0}) {
    const double k = a + sign * r;
    const Ellipse c{3 + k * std::cos(th), 4 + k * std::sin(th), r, r, 0};
    EXPECT_NEAR(EllipseIntersectionArea(e, c), sign < 0 ? kPi * r * r : 0, 1e-12);
  }
}

// Circles mapped by x -> A x + t, A = T(phi) diag(sx, sy), become ellipses
// (r sx, r sy, phi); IoU is affine invariant, so it is the circles' IoU.
// Extreme aspect ratios and sizes.
TEST(EllipseIoU, AffineImagesOfCircles) {
  const double r1 = 3, r2 = 5, phi = 0.9, c = std::cos(phi), s = std::sin(phi);
  for (const double d : {2.2, 4.0, 7.5}) {
    const double iou = IoUFrom(LensArea(r1, r2, d), kPi * 9, kPi * 25);
    for (const auto& [sx, sy] : std::vector<std::pair<double, double>>{
             {1, 1}, {1, 1e-3}, {3e3, 0.7}, {1e-4, 2}, {1e5, 1e5}}) {
      const double px = sx * d * 0.28, py = sy * d * 0.96;  // A (centre 2)
      const Ellipse e1{640, 480, r1 * sx, r1 * sy, phi};
      const Ellipse e2{640 + c * px - s * py, 480 + s * px + c * py, r2 * sx, r2 * sy, phi};
      EXPECT_NEAR(EllipseIoU(e1, e2), iou, 1e-9) << d << " " << sx << " " << sy;
    }
  }
}

TEST(EllipseIoU, RigidMotionScaleAndSymmetry) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 200; ++i) {
    const auto [e1, e2] = RandomPair(rng);
    const double iou = EllipseIoU(e1, e2);
    EXPECT_NEAR(EllipseIoU(e2, e1), iou, 1e-12);
    const double phi = 2 * kPi * Uniform(rng), k = 0.1 + 10 * Uniform(rng);
    const double c = std::cos(phi), s = std::sin(phi);
    auto move = [&](const Ellipse& e) {
      return Ellipse{k * (c * e.cx - s * e.cy) - 7, k * (s * e.cx + c * e.cy), k * e.a, k * e.b,
                     e.theta + phi};
    };
    EXPECT_NEAR(EllipseIoU(move(e1), move(e2)), iou, 1e-11);
  }
}

TEST(EllipseIoU, TinyAgainstHuge) {
  const double R = 1e3, r = 1e-3;
  const Ellipse huge{0, 0, R, R, 0};
  // Centred on the huge boundary, a line there to within r^2 / (2 R): half
  // of the tiny disc is inside.
  const Ellipse tiny{R * 0.6, R * 0.8, r, r, 0};
  EXPECT_NEAR(EllipseIntersectionArea(tiny, huge) / (kPi * r * r), 0.5, 1e-6);
  EXPECT_NEAR(EllipseIntersectionArea(huge, tiny) / (kPi * r * r), 0.5, 1e-6);
  const Ellipse inside{R * 0.5, 0, r, r / 2, 0.3};
  EXPECT_NEAR(EllipseIoU(inside, huge), 0.5 * r * r / (R * R), 1e-20);
}

TEST(EllipseIoU, RandomPairsAgainstProvenBracket) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 8; ++i) {
    const auto [e1, e2] = RandomPair(rng);
    const Bracket br = ChordBracket(e1, e2, 1000000);
    if (br.positive_nodes < 1000) continue;  // too small an overlap
    const double area = EllipseIntersectionArea(e1, e2);
    const double slack = 1e-12 * area;
    EXPECT_GE(area, br.lower - slack) << i;
    EXPECT_LE(area, br.upper + slack) << i;
    EXPECT_LT(br.upper - br.lower, 1e-7 * area) << i;  // a tight bracket
  }
}

TEST(EllipseIoU, RandomPairsAgainstMonteCarlo) {
  std::mt19937_64 rng(4);
  for (int i = 0; i < 3; ++i) {
    const auto [e1, e2] = RandomPair(rng);
    // Sample the bounding box of e1 (a transposed ellipse gives its height).
    const double hw = HalfWidth(e1);
    const double hh = HalfWidth(Ellipse{0, 0, e1.a, e1.b, kPi / 2 - e1.theta});
    const double x0 = e1.cx - hw, x1 = e1.cx + hw;
    const double y0 = e1.cy - hh, y1 = e1.cy + hh;
    const int n = 4000000;
    int64_t hits = 0;
    for (int k = 0; k < n; ++k) {
      const double x = x0 + (x1 - x0) * Uniform(rng);
      const double y = y0 + (y1 - y0) * Uniform(rng);
      hits += Inside(e1, x, y) && Inside(e2, x, y);
    }
    const double box = (x1 - x0) * (y1 - y0), p = double(hits) / n;
    const double sigma = box * std::sqrt(p * (1 - p) / n);  // binomial
    EXPECT_NEAR(EllipseIntersectionArea(e1, e2), box * p, 4.5 * sigma) << i;
  }
}

// ---- Ellipsoids ----

double BallVolume(double r) { return 4 * kPi / 3 * r * r * r; }

// Lens of two balls, radii R and r, centres d apart, |R - r| < d < R + r:
// the sum of two spherical caps.
double SphereLens(double R, double r, double d) {
  return kPi * std::pow(R + r - d, 2) *
         (d * d + 2 * d * r - 3 * r * r + 2 * d * R + 6 * r * R - 3 * R * R) / (12 * d);
}

TEST(EllipsoidIoU, ConcentricIdenticalDisjointNested) {
  std::mt19937_64 rng(5);
  const Eigen::Vector3d c(5, -2, 7);
  const Ellipsoid s1{c, Eigen::Vector3d::Constant(3), RandomRotation(rng)};
  const Ellipsoid s2{c, Eigen::Vector3d::Constant(5), RandomRotation(rng)};
  EXPECT_NEAR(EllipsoidIoU(s1, s2), 27.0 / 125.0, 1e-14);
  EXPECT_NEAR(EllipsoidIntersectionVolume(s2, s1), BallVolume(3), 1e-11);
  const Ellipsoid e{c, Eigen::Vector3d(40, 10, 2), RandomRotation(rng)};
  EXPECT_NEAR(EllipsoidIoU(e, e), 1, 1e-12);
  const Ellipsoid side{c + e.R.col(2) * 4.5, e.axes, e.R};  // side by side
  EXPECT_EQ(EllipsoidIoU(e, side), 0);
  // Nested: points of the inner one lie within 1 + 0.8 < 2 (e's shortest
  // axis) of e's centre.
  const Ellipsoid inner{c + e.R.col(0), Eigen::Vector3d(0.8, 0.5, 0.3), RandomRotation(rng)};
  const double ratio = (0.8 * 0.5 * 0.3) / (40 * 10 * 2.0);
  EXPECT_NEAR(EllipsoidIoU(e, inner), ratio, 1e-15);
  EXPECT_NEAR(EllipsoidIoU(inner, e), ratio, 1e-15);
}

TEST(EllipsoidIoU, EqualSpheresOffset) {
  const double r = 2, v = BallVolume(r);
  const Eigen::Vector3d dir = Eigen::Vector3d(1, -2, 0.5).normalized();
  for (const double d : {0.01, 0.5, 2.0, 3.5, 3.99}) {
    const double lens = kPi * (4 * r + d) * std::pow(2 * r - d, 2) / 12;
    const Ellipsoid s1{Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(r),
                       Eigen::Matrix3d::Identity()};
    const Ellipsoid s2{d * dir, s1.axes, s1.R};
    EXPECT_NEAR(EllipsoidIntersectionVolume(s1, s2), lens, 1e-9 * v) << d;
    EXPECT_NEAR(EllipsoidIoU(s1, s2), IoUFrom(lens, v, v), 1e-8) << d;
  }
}

// Balls mapped by x -> A x + t, A = Q diag(s), s descending, are ellipsoids
// (centre A c + t, axes r s, R = Q) of one shape; IoU is affine invariant.
TEST(EllipsoidIoU, AffineImagesOfSpheres) {
  std::mt19937_64 rng(7);
  const double R = 3, r = 2;
  for (const double d : {1.2, 2.5, 4.0, 4.9}) {
    const double iou = IoUFrom(SphereLens(R, r, d), BallVolume(R), BallVolume(r));
    for (const Eigen::Vector3d& s :
         {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(10, 2, 0.5), Eigen::Vector3d(300, 1, 0.9)}) {
      const Eigen::Matrix3d Q = RandomRotation(rng);
      const Eigen::Vector3d t(100, -50, 20), c2(0.36 * d, 0.48 * d, 0.8 * d);
      const Ellipsoid e1{t, R * s, Q};
      const Ellipsoid e2{Q * s.cwiseProduct(c2) + t, r * s, Q};
      EXPECT_NEAR(EllipsoidIoU(e1, e2), iou, 1e-7) << d << " " << s.x();
    }
  }
}

TEST(EllipsoidIoU, RandomPairsAgainstMonteCarlo) {
  std::mt19937_64 rng(9);
  auto random = [&](const Eigen::Vector3d& c) {
    Eigen::Vector3d axes = Eigen::Vector3d{Uniform(rng), Uniform(rng), Uniform(rng)} * 60 +
                           Eigen::Vector3d::Constant(5);
    std::sort(axes.data(), axes.data() + 3, std::greater<double>());
    return Ellipsoid{c, axes, RandomRotation(rng)};
  };
  auto inside = [](const Ellipsoid& e, const Eigen::Vector3d& x) {
    return (e.R.transpose() * (x - e.center)).cwiseQuotient(e.axes).squaredNorm() <= 1;
  };
  for (int i = 0; i < 3; ++i) {
    const Ellipsoid e1 = random(Eigen::Vector3d::Zero());
    const Ellipsoid e2 = random(30 * Eigen::Vector3d{Uniform(rng), Uniform(rng), Uniform(rng)});
    // The intersection of the bounding boxes.
    const Eigen::Vector3d h1 = (e1.R * e1.axes.asDiagonal()).rowwise().norm();
    const Eigen::Vector3d h2 = (e2.R * e2.axes.asDiagonal()).rowwise().norm();
    const Eigen::Vector3d lo = (e1.center - h1).cwiseMax(e2.center - h2);
    const Eigen::Vector3d hi = (e1.center + h1).cwiseMin(e2.center + h2);
    ASSERT_TRUE((hi.array() > lo.array()).all());
    const int n = 4000000;
    int64_t hits = 0;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d u{Uniform(rng), Uniform(rng), Uniform(rng)};
      const Eigen::Vector3d x = lo + (hi - lo).cwiseProduct(u);
      hits += inside(e1, x) && inside(e2, x);
    }
    const double box = (hi - lo).prod(), p = double(hits) / n;
    const double sigma = box * std::sqrt(p * (1 - p) / n);  // binomial
    EXPECT_NEAR(EllipsoidIntersectionVolume(e1, e2), box * p, 4.5 * sigma) << i;
    EXPECT_NEAR(EllipsoidIoU(e2, e1), EllipsoidIoU(e1, e2), 1e-8);
  }
}

TEST(IoU, InvalidInputsGiveZero) {
  const Ellipse e{0, 0, 2, 1, 0};
  EXPECT_EQ(EllipseIoU(e, Ellipse{0, 0, 0, 1, 0}), 0);
  EXPECT_EQ(EllipseIoU(Ellipse{0, NAN, 2, 1, 0}, e), 0);
  EXPECT_EQ(EllipseIntersectionArea(e, Ellipse{0, 0, 2, -1, 0}), 0);
  const Ellipsoid ball;
  Ellipsoid flat = ball, bad = ball;
  flat.axes.z() = 0;
  bad.center.x() = NAN;
  EXPECT_EQ(EllipsoidIoU(ball, flat), 0);
  EXPECT_EQ(EllipsoidIntersectionVolume(bad, ball), 0);
}

}  // namespace
}  // namespace occ
