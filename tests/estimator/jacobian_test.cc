// The analytic Jacobians of e-var's and evar-kl's residuals (refine.cc's
// AnalyticOffsetCost) against two independent derivatives of the same
// residuals: forward-mode automatic differentiation (Ceres Jets through the
// templated sensor model) and central finite differences of the residuals.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "estimator/estimator.h"
#include "estimator/internal/refine.h"
#include "tests/estimator/synthetic.h"

namespace occ {
namespace {

// A noisy ring track (offsets with Gaussian noise of their sigmas, so that
// no residual is zero) and parameters near, but not at, the truth.
struct Case {
  Track track;
  internal::RefineParams x;
};

Case NoisyCase(std::mt19937_64& rng, int views, double rotation_angle) {
  std::normal_distribution<double> N(0, 1);
  Ellipsoid gt = test::RandomObject(rng);
  if (rotation_angle >= 0) {
    gt.R = Eigen::AngleAxisd(rotation_angle, Eigen::Vector3d(N(rng), N(rng), N(rng)).normalized())
               .toRotationMatrix();
  }
  Case c;
  c.track = test::RingTrack(gt, views, rng);
  for (Observation& o : c.track.views) {
    for (int k = 0; k < 6; ++k) (*o.offsets)[k] += (*o.sigma)[k] * N(rng);
    o.ellipse = *EllipseFromOffsets(*o.offsets, *o.q);
  }
  c.x = internal::ToRefineParams(gt);
  if (rotation_angle != 0) {
    for (int k = 0; k < 9; ++k) c.x[k] += (k < 3 ? 0.02 : k < 6 ? 1.0 : 0.03) * N(rng);
  }
  return c;
}

// max |a - b| / (|b|_inf of the column + tiny), over every entry.
double ColumnRelativeError(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  const size_t rows = a.size() / 9;
  for (int p = 0; p < 9; ++p) {
    double scale = 1e-300;
    for (size_t i = 0; i < rows; ++i) scale = std::max(scale, std::abs(b[9 * i + p]));
    for (size_t i = 0; i < rows; ++i) {
      worst = std::max(worst, std::abs(a[9 * i + p] - b[9 * i + p]) / scale);
    }
  }
  return worst;
}

void ExpectJacobiansAgree(const Case& c, bool with_kl) {
  std::string reason;
  std::vector<double> r_analytic, r_auto, j_analytic, j_auto;
  ASSERT_TRUE(internal::EvaluateOffsetResiduals(c.track, c.x, with_kl, {},
                                                internal::Derivatives::kAnalytic, &r_analytic,
                                                &j_analytic, &reason))
      << reason;
  ASSERT_TRUE(internal::EvaluateOffsetResiduals(
      c.track, c.x, with_kl, {}, internal::Derivatives::kAutomatic, &r_auto, &j_auto, &reason))
      << reason;
  ASSERT_EQ(r_analytic.size(), c.track.views.size() * (with_kl ? 7 : 6));
  ASSERT_EQ(j_analytic.size(), 9 * r_analytic.size());
  for (size_t i = 0; i < r_analytic.size(); ++i) {
    EXPECT_NEAR(r_analytic[i], r_auto[i], 1e-10 * (1 + std::abs(r_auto[i]))) << "residual " << i;
  }
  EXPECT_LE(ColumnRelativeError(j_analytic, j_auto), 1e-9);
  // Central differences, step h per parameter kind; truncation O(h^2).
  std::vector<double> fd(j_analytic.size());
  for (int p = 0; p < 9; ++p) {
    const double h = p < 3 ? 1e-6 : p < 6 ? 1e-4 : 1e-6;
    internal::RefineParams plus = c.x, minus = c.x;
    plus[p] += h;
    minus[p] -= h;
    std::vector<double> rp, rm;
    ASSERT_TRUE(internal::EvaluateOffsetResiduals(
        c.track, plus, with_kl, {}, internal::Derivatives::kAnalytic, &rp, nullptr, &reason));
    ASSERT_TRUE(internal::EvaluateOffsetResiduals(
        c.track, minus, with_kl, {}, internal::Derivatives::kAnalytic, &rm, nullptr, &reason));
    for (size_t i = 0; i < rp.size(); ++i) fd[9 * i + p] = (rp[i] - rm[i]) / (2 * h);
  }
  EXPECT_LE(ColumnRelativeError(j_analytic, fd), 1e-5);
}

TEST(Jacobian, AnalyticMatchesJetsAndFiniteDifferences) {
  std::mt19937_64 rng(41);
  for (int trial = 0; trial < 8; ++trial) {
    const Case c = NoisyCase(rng, 6 + 3 * trial, -1);
    for (bool with_kl : {false, true}) {
      SCOPED_TRACE("trial " + std::to_string(trial) + (with_kl ? " evar-kl" : " e-var"));
      ExpectJacobiansAgree(c, with_kl);
    }
  }
}

// Ceres's angle-axis conversion switches to R = I + [aa]x below a rotation
// of about 1.5e-8 rad: both branches, and a rotation near pi.
TEST(Jacobian, SmallAndLargeRotations) {
  std::mt19937_64 rng(43);
  for (double angle : {0.0, 1e-9, 3.1}) {
    const Case c = NoisyCase(rng, 9, angle);
    for (bool with_kl : {false, true}) {
      SCOPED_TRACE("angle " + std::to_string(angle) + (with_kl ? " evar-kl" : " e-var"));
      ExpectJacobiansAgree(c, with_kl);
    }
  }
}

// What RefineOffsets hands Ceres, 10 residuals and their Jacobian, has the
// full problem's normal equations and cost: J~^T J~ = J^T J, J~^T r~ = J^T r,
// |r~| = |r| (compared in the scale of each entry's column), also where the
// views leave the problem degenerate.
void ExpectCompressionKeepsTheNormalEquations(const Case& c, bool with_kl) {
  std::string reason;
  std::vector<double> r, j, rc, jc;
  ASSERT_TRUE(internal::EvaluateOffsetResiduals(c.track, c.x, with_kl, {},
                                                internal::Derivatives::kAnalytic, &r, &j, &reason))
      << reason;
  ASSERT_TRUE(internal::EvaluateOffsetResiduals(
      c.track, c.x, with_kl, {}, internal::Derivatives::kCompressed, &rc, &jc, &reason))
      << reason;
  ASSERT_EQ(rc.size(), 10u);
  ASSERT_EQ(jc.size(), 90u);
  const auto normal = [](const std::vector<double>& res, const std::vector<double>& jac,
                         Eigen::Matrix<double, 9, 9>* a, Eigen::Matrix<double, 9, 1>* b) {
    a->setZero();
    b->setZero();
    for (size_t i = 0; i < res.size(); ++i) {
      const Eigen::Map<const Eigen::Matrix<double, 9, 1>> row(&jac[9 * i]);
      *a += row * row.transpose();
      *b += res[i] * row;
    }
  };
  Eigen::Matrix<double, 9, 9> a, ac;
  Eigen::Matrix<double, 9, 1> b, bc;
  normal(r, j, &a, &b);
  normal(rc, jc, &ac, &bc);
  double ss = 0, ssc = 0;
  for (double v : r) ss += v * v;
  for (double v : rc) ssc += v * v;
  EXPECT_NEAR(ssc, ss, 1e-12 * ss);
  for (int p = 0; p < 9; ++p) {
    for (int q = 0; q < 9; ++q) {
      EXPECT_NEAR(ac(p, q), a(p, q), 1e-9 * std::sqrt(a(p, p) * a(q, q))) << p << "," << q;
    }
    // J^T r against |J column| |r|, the scale of its rounding.
    EXPECT_NEAR(bc(p), b(p), 1e-9 * std::sqrt(a(p, p) * ss)) << p;
  }
  // Residual-only evaluations carry the cost.
  std::vector<double> ro;
  ASSERT_TRUE(internal::EvaluateOffsetResiduals(
      c.track, c.x, with_kl, {}, internal::Derivatives::kCompressed, &ro, nullptr, &reason));
  double sso = 0;
  for (double v : ro) sso += v * v;
  EXPECT_NEAR(sso, ss, 1e-12 * ss);
}

TEST(Jacobian, CompressedProblemKeepsTheNormalEquationsAndCost) {
  std::mt19937_64 rng(47);
  for (int trial = 0; trial < 6; ++trial) {
    const Case c = NoisyCase(rng, 5 + 10 * trial, -1);
    for (bool with_kl : {false, true}) {
      SCOPED_TRACE("trial " + std::to_string(trial) + (with_kl ? " evar-kl" : " e-var"));
      ExpectCompressionKeepsTheNormalEquations(c, with_kl);
    }
  }
  // One view three times: the views leave directions of the parameters
  // undetermined (J^T J singular), where the compression takes its
  // eigendecomposition branch.
  std::normal_distribution<double> N(0, 1);
  Case one;
  const Ellipsoid gt = test::RandomObject(rng);
  one.track = test::RingTrack(gt, 3, rng);
  one.track.views[1] = one.track.views[2] = one.track.views[0];
  one.x = internal::ToRefineParams(gt);
  for (int k = 0; k < 9; ++k) one.x[k] += (k < 3 ? 0.01 : k < 6 ? 0.5 : 0.01) * N(rng);
  for (bool with_kl : {false, true}) {
    SCOPED_TRACE(with_kl ? "one view evar-kl" : "one view e-var");
    ExpectCompressionKeepsTheNormalEquations(one, with_kl);
  }
}

}  // namespace
}  // namespace occ
