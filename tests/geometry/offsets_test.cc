// Paper eq. 1 offsets, eq. 3 rectification, eq. 4 normalised ellipses and
// the eq. 8 Gaussian KL divergence.
#include "geometry/offsets.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/common/random_geometry.h"

namespace occ {
namespace {

TEST(Offsets, SquareFromBoxFollowsTheSpec) {
  const Square q = SquareFromBox({10, 20, 30, 40});
  EXPECT_DOUBLE_EQ(q.x, 25);
  EXPECT_DOUBLE_EQ(q.y, 40);
  EXPECT_DOUBLE_EQ(q.l, 50);
}

TEST(Offsets, FullyVisibleEllipseHasZeroScaleOffset) {
  // With Q built from the ellipse's own bounding box, Ql = El (the box
  // diagonal is 2 sqrt(a^2 + b^2)) and the centres agree: s = 1, ds = 0,
  // dx = dy = 0, and da = log(2a/El), db = log(2b/El).
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 100; ++trial) {
    const Ellipse e = test::RandomEllipse(rng);
    const Square q = SquareFromBox(BoundingBox(e));
    const Offsets d = OffsetsFromEllipse(e, q);
    const double El = 2 * std::sqrt(e.a * e.a + e.b * e.b);
    EXPECT_NEAR(VisibilityScale(e, q), 1, 1e-12);
    EXPECT_NEAR(d[kDs], 0, 1e-12);
    EXPECT_NEAR(d[kDx], 0, 1e-12);
    EXPECT_NEAR(d[kDy], 0, 1e-12);
    EXPECT_NEAR(d[kDa], std::log(2 * e.a / El), 1e-12);
    EXPECT_NEAR(d[kDb], std::log(2 * e.b / El), 1e-12);
    EXPECT_DOUBLE_EQ(d[kDtheta], e.theta / kPi);
  }
}

TEST(Offsets, RoundTripForRandomEllipsesAndSquaresDownToTinyS) {
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> U(0, 1);
  for (int trial = 0; trial < 2000; ++trial) {
    const Ellipse e = test::RandomEllipse(rng);
    const double El = 2 * std::hypot(e.a, e.b);
    // s from 1 down to 1e-9, log-uniformly.
    const double s = std::pow(10.0, -9 * U(rng) * U(rng));
    const Square q{e.cx + (U(rng) - 0.5) * e.a, e.cy + (U(rng) - 0.5) * e.b, s * El};
    const Offsets d = OffsetsFromEllipse(e, q);
    for (double v : d) EXPECT_TRUE(std::isfinite(v));
    // Bounded magnitudes as s -> 0 (the point of eq. 1).
    EXPECT_LT(std::abs(d[kDx]), 1);
    EXPECT_LT(std::abs(d[kDy]), 1);
    EXPECT_GT(d[kDs], std::log(0.5));
    const auto back = EllipseFromOffsets(d, q);
    ASSERT_TRUE(back.has_value());
    // Recovering s = 2 exp(ds) - 1 loses about eps / s relatively.
    const double tol = 1e-12 + 4e-16 / s;
    EXPECT_NEAR(back->a / e.a, 1, tol);
    EXPECT_NEAR(back->b / e.b, 1, tol);
    EXPECT_NEAR((back->cx - e.cx) / e.a, 0, tol);
    EXPECT_NEAR((back->cy - e.cy) / e.a, 0, tol);
    EXPECT_NEAR(back->theta, e.theta, 1e-12);
  }
}

TEST(Offsets, InvalidOffsetsGiveNoEllipse) {
  const Square q{0, 0, 10};
  EXPECT_FALSE(EllipseFromOffsets({0, 0, 0, 0, 0, std::log(0.5)}, q));
  EXPECT_FALSE(EllipseFromOffsets({0, 0, 0, 0, 0, -1}, q));
  EXPECT_FALSE(EllipseFromOffsets({0, NAN, 0, 0, 0, 0}, q));
  EXPECT_FALSE(EllipseFromOffsets({0, 0, 0, 0, 0, 0}, Square{0, 0, 0}));
  EXPECT_FALSE(NormalisedEllipse({0, 0, 0, 0, 0, -0.7}));
}

TEST(Offsets, AngleRectificationWrapsIntoHalfOpenRange) {
  const double eps = 1e-3;
  // pi/2 - eps and -pi/2 + eps are axis directions 2 eps apart.
  EXPECT_NEAR(RectifiedAngleDifference(kPi / 2 - eps, -kPi / 2 + eps), -2 * eps, 1e-12);
  EXPECT_NEAR(RectifiedAngleDifference(-kPi / 2 + eps, kPi / 2 - eps), 2 * eps, 1e-12);
  EXPECT_NEAR(RectifiedAngleDifference(0.3, 0.1), 0.2, 1e-15);
  EXPECT_NEAR(RectifiedAngleDifference(kPi / 2, -kPi / 2), 0, 1e-15);
  // Exactly perpendicular: +pi/2 (the range is (-pi/2, pi/2]).
  EXPECT_DOUBLE_EQ(RectifiedAngleDifference(kPi / 2, 0), kPi / 2);
  EXPECT_DOUBLE_EQ(RectifiedAngleDifference(0, kPi / 2), kPi / 2);
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> U(-10, 10);
  for (int i = 0; i < 1000; ++i) {
    const double a = U(rng), b = U(rng);
    const double r = RectifiedAngleDifference(a, b);
    EXPECT_GT(r, -kPi / 2);
    EXPECT_LE(r, kPi / 2);
    // r equals a - b modulo pi.
    EXPECT_NEAR(std::sin(r - (a - b)), 0, 1e-9);
    EXPECT_NEAR(RectifiedThetaOffsetDifference(a / kPi, b / kPi), r / kPi, 1e-13);
  }
}

TEST(Offsets, NormalisedEllipseIsTheEllipseInQsFrame) {
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> U(0, 1);
  for (int trial = 0; trial < 500; ++trial) {
    const Ellipse e = test::RandomEllipse(rng);
    const Square q{e.cx + 20 * (U(rng) - 0.5), e.cy + 20 * (U(rng) - 0.5),
                   (0.05 + 0.95 * U(rng)) * 2 * std::hypot(e.a, e.b)};
    const auto n = NormalisedEllipse(OffsetsFromEllipse(e, q));
    ASSERT_TRUE(n.has_value());
    const Ellipse direct = NormaliseByQ(e, q);
    EXPECT_NEAR(n->cx, (e.cx - q.x) / q.l, 1e-12);
    EXPECT_NEAR(n->cy, (e.cy - q.y) / q.l, 1e-12);
    EXPECT_NEAR(n->a, e.a / q.l, 1e-12 * n->a);
    EXPECT_NEAR(n->b, e.b / q.l, 1e-12 * n->b);
    EXPECT_NEAR(n->theta, e.theta, 1e-15);
    EXPECT_NEAR(direct.a, e.a / q.l, 1e-15 * direct.a);
  }
}

TEST(Offsets, KLDivergenceClosedForms) {
  // Identical: zero. Concentric circles rg, rp: rg^2/rp^2 - 1 + 2 ln(rp/rg).
  // A shift d of the mean adds d^2 / (2 rp^2).
  const Ellipse g{3, 4, 5, 2, 0.4};
  EXPECT_NEAR(GaussianKL(g, g), 0, 1e-15);
  const double rg = 2, rp = 3, dshift = 1.5;
  EXPECT_NEAR(GaussianKL({0, 0, rg, rg, 0}, {0, 0, rp, rp, 0}),
              rg * rg / (rp * rp) - 1 + 2 * std::log(rp / rg), 1e-14);
  EXPECT_NEAR(GaussianKL({0, 0, rg, rg, 0}, {dshift, 0, rp, rp, 0}),
              rg * rg / (rp * rp) - 1 + 2 * std::log(rp / rg) + dshift * dshift / (2 * rp * rp),
              1e-14);
  // Axis-aligned ellipses: sum over axes of the 1D terms.
  const double ag = 4, bg = 1, ap = 2, bp = 3;
  const double expect =
      0.5 * (ag * ag / (ap * ap) + bg * bg / (bp * bp)) - 1 + std::log(ap * bp / (ag * bg));
  EXPECT_NEAR(GaussianKL({0, 0, ag, bg, 0}, {0, 0, ap, bp, 0}), expect, 1e-14);
  // Rotating both by the same angle changes nothing; a quarter turn of one
  // axis is the same as swapping its semi-axes.
  EXPECT_NEAR(GaussianKL({0, 0, ag, bg, 0.7}, {0, 0, ap, bp, 0.7}), expect, 1e-13);
  EXPECT_NEAR(GaussianKL({0, 0, ag, bg, 0}, {0, 0, bp, ap, kPi / 2}), expect, 1e-13);
  // Non-negative and asymmetric in general.
  std::mt19937_64 rng(25);
  for (int i = 0; i < 200; ++i) {
    const Ellipse a = test::RandomEllipse(rng), b = test::RandomEllipse(rng);
    EXPECT_GE(GaussianKL(a, b), -1e-12);
  }
}

TEST(Offsets, NormalisedDivergenceIsScaleInvariant) {
  // Scaling the whole image (ellipses and Q) leaves the eq. 4/8 divergence
  // unchanged: the point of normalising by Q.
  const Ellipse g{100, 120, 40, 25, 0.3}, p{104, 118, 43, 22, 0.36};
  const Square q{96, 121, 35};
  const double base = NormalisedDivergence(g, p, q);
  EXPECT_GT(base, 0);
  for (double k : {0.01, 0.5, 3.0, 100.0}) {
    const Ellipse gk{g.cx * k, g.cy * k, g.a * k, g.b * k, g.theta};
    const Ellipse pk{p.cx * k, p.cy * k, p.a * k, p.b * k, p.theta};
    EXPECT_NEAR(NormalisedDivergence(gk, pk, {q.x * k, q.y * k, q.l * k}), base,
                1e-12 * base + 1e-15);
  }
}

}  // namespace
}  // namespace occ
