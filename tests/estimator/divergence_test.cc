// evar-kl's divergence term (paper eq. 9 and 12) against values worked out
// here by hand: the projection of a sphere on the optical axis is a circle
// of known radius, and the Gaussian KL divergence of a circle to an ellipse
// has a closed form in the ellipse's own axes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "estimator/estimator.h"
#include "estimator/internal/refine.h"
#include "estimator/sensor_model.h"
#include "geometry/iou.h"
#include "geometry/offsets.h"
#include "tests/estimator/synthetic.h"

namespace occ {
namespace {

constexpr double kF = 500, kCx = 320, kCy = 240;

Camera AxisCamera() {
  Camera cam;
  cam.K << kF, 0, kCx, 0, kF, kCy, 0, 0, 1;
  cam.R_w2c.setIdentity();
  cam.t_w2c.setZero();
  return cam;
}

// A sphere of radius r at depth z on the optical axis subtends a cone of
// half-angle asin(r / z): its image is the circle about the principal point
// of radius f tan(asin(r / z)) = f r / sqrt(z^2 - r^2).
double SphereImageRadius(double r, double z) { return kF * r / std::sqrt(z * z - r * r); }

// D_KL(N(m, rho^2 I) || N(c, S_e)) for the ellipse e = (c, a, b, theta): the
// trace, Mahalanobis and log-determinant terms in e's own axes.
double KlCircleToEllipse(double mx, double my, double rho, const Ellipse& e) {
  const double du = e.cx - mx, dv = e.cy - my;
  const double along = du * std::cos(e.theta) + dv * std::sin(e.theta);
  const double across = -du * std::sin(e.theta) + dv * std::cos(e.theta);
  const double trace = rho * rho * (1 / (e.a * e.a) + 1 / (e.b * e.b));
  const double maha = along * along / (e.a * e.a) + across * across / (e.b * e.b);
  const double log_det = std::log(e.a * e.a * e.b * e.b / std::pow(rho, 4));
  return 0.5 * (trace + maha) - 1 + 0.5 * log_det;
}

std::array<double, 12> RowMajor(const Camera& cam) {
  const Eigen::Matrix<double, 3, 4> P = cam.P();
  std::array<double, 12> out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) out[4 * r + c] = P(r, c);
  }
  return out;
}

// The estimator's projection of a sphere of radius r at depth z on the
// optical axis of AxisCamera().
bool ProjectSphereOnTheAxis(double r, double z, internal::ConicShape<double>* s) {
  const double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double c[3] = {0, 0, z};
  const double ax2[3] = {r * r, r * r, r * r};
  const std::array<double, 12> P = RowMajor(AxisCamera());
  return internal::ProjectToShape(R, c, ax2, P.data(), s);
}

TEST(Divergence, SphereOnTheAxisAgainstTheClosedForm) {
  const double r = 50, z = 1000;
  const double rho = SphereImageRadius(r, z);
  internal::ConicShape<double> s;
  ASSERT_TRUE(ProjectSphereOnTheAxis(r, z, &s));
  EXPECT_NEAR(s.cx, kCx, 1e-9);
  EXPECT_NEAR(s.cy, kCy, 1e-9);
  EXPECT_NEAR(s.s00, rho * rho, 1e-7);
  EXPECT_NEAR(s.s11, rho * rho, 1e-7);
  EXPECT_NEAR(s.s01, 0, 1e-9);
  for (const Ellipse& det :
       {Ellipse{kCx + 3, kCy - 2, 40, 25, 0.3}, Ellipse{kCx - 7, kCy + 1, 26, 24, -1.2},
        Ellipse{kCx, kCy, 60, 8, 1.5}, Ellipse{kCx, kCy, rho, rho, 0}}) {
    const double want = KlCircleToEllipse(kCx, kCy, rho, det);
    const double got = internal::KlToDetection(s, internal::GaussianOfEllipse(det));
    EXPECT_NEAR(got, want, 1e-9 * (1 + want)) << det.a << " " << det.b;
    EXPECT_GE(got, -1e-12);
  }
  // The model ellipse is the first argument of the divergence (the paper's
  // GT, eq. 8), the detection the second: a detection twice the circle's
  // size gives 0.5 (2 / 4) - 1 + ln 4 = ln 4 - 0.75, its reverse (the
  // detection half the size) 0.5 (2 * 4) - 1 - ln 4 = 3 - ln 4.
  const Ellipse twice{kCx, kCy, 2 * rho, 2 * rho, 0};
  EXPECT_NEAR(internal::KlToDetection(s, internal::GaussianOfEllipse(twice)), std::log(4.0) - 0.75,
              1e-9);
  const Ellipse half{kCx, kCy, rho / 2, rho / 2, 0};
  EXPECT_NEAR(internal::KlToDetection(s, internal::GaussianOfEllipse(half)), 3 - std::log(4.0),
              1e-9);
}

// Eq. 9 computes kappa on ellipses normalised by Q (eq. 4); KL divergence is
// invariant under the common affine map, so kappa in pixels is the same for
// any Q.
TEST(Divergence, SameForEveryQ) {
  const double r = 40, z = 800;
  const double rho = SphereImageRadius(r, z);
  internal::ConicShape<double> s;
  ASSERT_TRUE(ProjectSphereOnTheAxis(r, z, &s));
  const Ellipse model{kCx, kCy, rho, rho, 0};
  const Ellipse det{kCx + 4, kCy + 3, 1.2 * rho, 0.7 * rho, 0.6};
  const double want = KlCircleToEllipse(kCx, kCy, rho, det);
  for (const Square& q :
       {Square{kCx, kCy, 10}, Square{kCx - 30, kCy + 12, 35}, Square{0, 0, 400}}) {
    EXPECT_NEAR(NormalisedDivergence(model, det, q), want, 1e-9 * want);
  }
  EXPECT_NEAR(internal::KlToDetection(s, internal::GaussianOfEllipse(det)), want, 1e-9 * want);
}

// The residuals evar-kl minimises: (e - tau) / sigma per offset and
// kappa / sigma_obs, sigma_obs a standard deviation (squared: eq. 12's
// ||kappa||^2 over lambda = sigma_obs^2).
TEST(Divergence, ResidualsOfEq12) {
  const double r = 50, z = 1000;
  const double rho = SphereImageRadius(r, z);
  Ellipsoid sphere;
  sphere.center = Eigen::Vector3d(0, 0, z);
  sphere.axes = Eigen::Vector3d::Constant(r);
  sphere.R.setIdentity();
  Track t;
  for (int i = 0; i < 3; ++i) {
    Observation o;
    o.im_id = i;
    o.camera = AxisCamera();
    const Ellipse det{kCx + 2 + i, kCy - 1, 1.1 * rho, 0.8 * rho, 0.2 + 0.5 * i};
    o.ellipse = det;
    o.q = Square{kCx + 5, kCy - 4, 1.5 * rho};
    o.offsets = OffsetsFromEllipse(det, *o.q);
    o.sigma = std::array<double, 6>{0.01, 0.02, 0.03, 0.04, 0.05, 0.06};
    o.sigma_obs = 0.02 * (i + 1);
    t.views.push_back(o);
  }
  std::string reason;
  const auto plain = internal::OffsetResiduals(t, sphere, false, {}, &reason);
  const auto full = internal::OffsetResiduals(t, sphere, true, {}, &reason);
  ASSERT_TRUE(plain && full) << reason;
  ASSERT_EQ(plain->size(), 18u);
  ASSERT_EQ(full->size(), 21u);
  const Ellipse model{kCx, kCy, rho, rho, 0};
  for (int i = 0; i < 3; ++i) {
    const Observation& o = t.views[i];
    const Offsets tau = OffsetsFromEllipse(model, *o.q);
    for (int k = 0; k < 6; ++k) {
      if (k == kDtheta) continue;  // a circle has no angle
      const double want = ((*o.offsets)[k] - tau[k]) / (*o.sigma)[k];
      // 1e-4: the projection softens a circle's axes by a relative 1e-6.
      EXPECT_NEAR((*plain)[6 * i + k], want, 1e-4) << "view " << i << " " << k;
      EXPECT_NEAR((*full)[7 * i + k], want, 1e-4);
    }
    const double kappa = KlCircleToEllipse(kCx, kCy, rho, *o.ellipse);
    EXPECT_NEAR((*full)[7 * i + 6], kappa / *o.sigma_obs, 1e-7 * kappa);
  }
}

double HalfSquares(const std::vector<double>& r) {
  double sum = 0;
  for (double v : r) sum += v * v;
  return sum / 2;
}

// Each refinement reaches the minimum of its own objective: at evar-kl's
// solution eq. 12 is no higher than at e-var's, and e-var's offset cost no
// higher than at evar-kl's. Noisy tracks: offsets with Gaussian noise of the
// reported sigmas (sigma_obs as RingTrack draws it).
TEST(Divergence, EachRefinementMinimisesItsObjective) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> N(0, 1);
  for (int trial = 0; trial < 6; ++trial) {
    const Ellipsoid gt = test::RandomObject(rng);
    Track t = test::RingTrack(gt, 8 + 4 * trial, rng);
    for (Observation& o : t.views) {
      for (int k = 0; k < 6; ++k) (*o.offsets)[k] += (*o.sigma)[k] * N(rng);
      o.ellipse = *EllipseFromOffsets(*o.offsets, *o.q);
    }
    const EstimateOutcome ev = Estimate(EstimationMethod::kEVar, t);
    const EstimateOutcome kl = Estimate(EstimationMethod::kEVarKl, t);
    ASSERT_TRUE(ev.ok && kl.ok) << ev.reason << kl.reason;
    std::string reason;
    const auto cost = [&](const Ellipsoid& e, bool with_kl) {
      const auto r = internal::OffsetResiduals(t, e, with_kl, {}, &reason);
      EXPECT_TRUE(r) << reason;
      return r ? HalfSquares(*r) : 0.0;
    };
    EXPECT_LE(cost(kl.ellipsoid, true), cost(ev.ellipsoid, true) * (1 + 1e-6)) << "trial " << trial;
    EXPECT_LE(cost(ev.ellipsoid, false), cost(kl.ellipsoid, false) * (1 + 1e-6))
        << "trial " << trial;
    EXPECT_GE(100 * EllipsoidIoU(gt, kl.ellipsoid), 85) << "trial " << trial;
  }
}

}  // namespace
}  // namespace occ

namespace occ {
namespace {

// What the divergence term adds (paper section IV): a per-detection weight
// from sigma_obs. Views whose noise is scaled by a quality factor q (E[q^2]
// = 1, so the reported sigmas stay the offsets' true marginal standard
// deviations) that only sigma_obs knows (the RMS divergence of draws with
// that q): evar-kl, which can weight the views by it, beats e-var on average.
TEST(Divergence, EvarKlUsesAnInformativeSigmaObs) {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> N(0, 1);
  double sum_ev = 0, sum_kl = 0;
  const int trials = 24;
  for (int trial = 0; trial < trials; ++trial) {
    const Ellipsoid gt = test::RandomObject(rng);
    Track t = test::RingTrack(gt, 12, rng);
    for (Observation& o : t.views) {
      const double tau = 0.6;
      const double q = std::exp(tau * N(rng) - tau * tau);
      const Offsets exact = *o.offsets;
      const Ellipse truth = *o.ellipse;
      auto draw = [&](double scale) {
        Offsets d = exact;
        for (int k = 0; k < 6; ++k) d[k] += scale * (*o.sigma)[k] * N(rng);
        return d;
      };
      o.offsets = draw(q);
      o.ellipse = *EllipseFromOffsets(*o.offsets, *o.q);
      double sum2 = 0;
      for (int k = 0; k < 64; ++k) {
        const double div = NormalisedDivergence(truth, *EllipseFromOffsets(draw(q), *o.q), *o.q);
        sum2 += div * div;
      }
      o.sigma_obs = std::sqrt(sum2 / 64);
    }
    const EstimateOutcome ev = Estimate(EstimationMethod::kEVar, t);
    const EstimateOutcome kl = Estimate(EstimationMethod::kEVarKl, t);
    ASSERT_TRUE(ev.ok && kl.ok) << ev.reason << kl.reason;
    sum_ev += 100 * EllipsoidIoU(gt, ev.ellipsoid);
    sum_kl += 100 * EllipsoidIoU(gt, kl.ellipsoid);
  }
  RecordProperty("o3d_e_var", std::to_string(sum_ev / trials));
  RecordProperty("o3d_evar_kl", std::to_string(sum_kl / trials));
  EXPECT_GT(sum_kl / trials, sum_ev / trials + 0.2)
      << "e-var " << sum_ev / trials << " evar-kl " << sum_kl / trials;
}

}  // namespace
}  // namespace occ
