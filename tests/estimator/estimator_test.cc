// Estimators on exact synthetic tracks: the truth is the ellipsoid the
// ellipses were projected from (tests/estimator/synthetic.h).
#include "estimator/estimator.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "estimator/internal/refine.h"
#include "estimator/linear_solvers.h"
#include "geometry/iou.h"
#include "tests/estimator/synthetic.h"

namespace occ {
namespace {

double O3d(const Ellipsoid& a, const Ellipsoid& b) { return 100 * EllipsoidIoU(a, b); }

class ExactTracks : public ::testing::TestWithParam<EstimationMethod> {};

TEST_P(ExactTracks, RecoverTheEllipsoid) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 8; ++trial) {
    const Ellipsoid gt = test::RandomObject(rng);
    const int n = 3 + trial * 4;
    const Track t = test::RingTrack(gt, n, rng);
    const EstimateOutcome out = Estimate(GetParam(), t);
    ASSERT_TRUE(out.ok) << ToString(GetParam()) << " trial " << trial << ": " << out.reason;
    EXPECT_GE(O3d(gt, out.ellipsoid), 99.5)
        << ToString(GetParam()) << " trial " << trial << " views " << n;
    EXPECT_LT((out.ellipsoid.center - gt.center).norm(), 0.5);
    EXPECT_EQ(out.views_used.size(), static_cast<size_t>(n));
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, ExactTracks,
                         ::testing::Values(EstimationMethod::kEllipsePlus, EstimationMethod::kEVar,
                                           EstimationMethod::kEVarKl, EstimationMethod::kBboxPlus),
                         [](const auto& info) {
                           std::string s = ToString(info.param);
                           for (char& c : s) c = c == '-' ? '_' : c;
                           return s;
                         });

// The refinements converge back to the truth from a perturbed start.
TEST(Refine, ConvergeFromPerturbedStart) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 4; ++trial) {
    const Ellipsoid gt = test::RandomObject(rng);
    const Track t = test::RingTrack(gt, 12, rng);
    Ellipsoid start = gt;
    start.center += Eigen::Vector3d(6, -5, 4);
    start.axes = gt.axes.cwiseProduct(Eigen::Vector3d(1.15, 0.9, 1.1));
    start.R =
        gt.R * Eigen::AngleAxisd(0.15, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    std::string reason;
    for (bool kl : {false, true}) {
      const auto e = internal::RefineOffsets(t, start, kl, {}, &reason);
      ASSERT_TRUE(e) << reason;
      EXPECT_GE(O3d(gt, *e), 99.9) << "kl " << kl << " trial " << trial;
    }
    const auto b = internal::RefineBoxes(t, start, {}, &reason);
    ASSERT_TRUE(b) << reason;
    EXPECT_GE(O3d(gt, *b), 99.0) << "boxes trial " << trial;
  }
}

// Re-centring: the conic solver is exact in any conditioning frame, also
// one centred far from the object (a sign error in P_f = P T or in the way
// back, Q*_w = T Q*_f T^T, is only harmless for a frame at the origin).
TEST(ClosedForm, ExactInAnyFrame) {
  std::mt19937_64 rng(3);
  const Ellipsoid gt = test::RandomObject(rng);
  const Track t = test::RingTrack(gt, 6, rng);
  std::vector<ProjectionMatrix> P;
  std::vector<Ellipse> ellipses;
  for (const Observation& o : t.views) {
    P.push_back(o.camera.P());
    ellipses.push_back(*o.ellipse);
  }
  const Eigen::Vector3d offsets[] = {Eigen::Vector3d::Zero(), Eigen::Vector3d(300, -200, 150),
                                     Eigen::Vector3d(-40, 25, -30)};
  for (const Eigen::Vector3d& off : offsets) {
    for (double scale : {30.0, 100.0}) {
      ConditioningFrame f;
      f.centre = gt.center + off;
      f.scale = scale;
      const LinearQuadric lq = DualQuadricFromConics(P, ellipses, f);
      ASSERT_TRUE(lq.ok) << lq.reason;
      EXPECT_LT(lq.residual_ratio, 1e-6);
      const auto e = EllipsoidFromDualQuadric(lq.Q_star);
      ASSERT_TRUE(e);
      EXPECT_LT((e->center - gt.center).norm(), 1e-5) << off.transpose();
      EXPECT_LT((e->axes - gt.axes).norm(), 1e-5);
      EXPECT_GE(O3d(gt, *e), 99.999);
      // Centre read off Q* directly, ellipsoid or not.
      const auto c = DualQuadricCentre(lq.Q_star);
      ASSERT_TRUE(c);
      EXPECT_LT((*c - gt.center).norm(), 1e-5);
    }
  }
  // The two-pass solver from a poor first frame.
  ConditioningFrame bad;
  bad.centre = gt.center + Eigen::Vector3d(500, 500, 500);
  bad.scale = 1000;
  std::string reason;
  const auto e = TwoPassConics(P, ellipses, bad, &reason);
  ASSERT_TRUE(e) << reason;
  EXPECT_LT((e->center - gt.center).norm(), 1e-6);
}

TEST(ClosedForm, PlanesExactInAnyFrame) {
  std::mt19937_64 rng(4);
  const Ellipsoid gt = test::RandomObject(rng);
  const Track t = test::RingTrack(gt, 5, rng);
  std::vector<Eigen::Vector4d> planes;
  for (const Observation& o : t.views) {
    const Eigen::Vector4d b = BoundingBox(*o.ellipse);
    const Eigen::Vector3d lines[4] = {
        {1, 0, -b(0)}, {0, 1, -b(1)}, {1, 0, -(b(0) + b(2))}, {0, 1, -(b(1) + b(3))}};
    for (const auto& l : lines) planes.push_back(o.camera.P().transpose() * l);
  }
  ConditioningFrame f;
  f.centre = gt.center + Eigen::Vector3d(-250, 120, 80);
  f.scale = 70;
  const LinearQuadric lq = DualQuadricFromPlanes(planes, f);
  ASSERT_TRUE(lq.ok) << lq.reason;
  const auto e = EllipsoidFromDualQuadric(lq.Q_star);
  ASSERT_TRUE(e);
  EXPECT_LT((e->center - gt.center).norm(), 1e-5);
  EXPECT_GE(O3d(gt, *e), 99.999);
}

TEST(Failures, FewViewsReportedNotNan) {
  std::mt19937_64 rng(8);
  const Ellipsoid gt = test::RandomObject(rng);
  for (int n : {0, 1, 2}) {
    const Track t = test::RingTrack(gt, n, rng);
    for (EstimationMethod m : AllEstimationMethods()) {
      const EstimateOutcome out = Estimate(m, t);
      EXPECT_FALSE(out.ok);
      EXPECT_NE(out.reason.find("needs 3"), std::string::npos) << out.reason;
      EXPECT_TRUE(out.ellipsoid.center.allFinite());
    }
  }
}

TEST(Failures, OneCameraCentreIsDegenerate) {
  std::mt19937_64 rng(9);
  const Ellipsoid gt = test::RandomObject(rng);
  Track t = test::RingTrack(gt, 6, rng);
  // Every view from the same centre, turned a little: only the cone is seen.
  const Eigen::Vector3d eye = gt.center + Eigen::Vector3d(400, 0, 200);
  for (size_t i = 0; i < t.views.size(); ++i) {
    Observation& o = t.views[i];
    o.camera = LookAt(eye, gt.center + Eigen::Vector3d(0, 8.0 * i - 20, 5.0 * i - 10),
                      test::TestIntrinsics());
    o.ellipse = test::ExactEllipse(gt, o.camera);
    o.bbox = test::BopBox(BoundingBox(*o.ellipse));
    o.offsets = OffsetsFromEllipse(*o.ellipse, *o.q);
  }
  for (EstimationMethod m : AllEstimationMethods()) {
    const EstimateOutcome out = Estimate(m, t);
    EXPECT_FALSE(out.ok) << ToString(m);
    EXPECT_FALSE(out.reason.empty());
  }
}

// An object behind one camera still gives that camera a valid-looking
// (phantom) ellipse from C* = P Q* P^T; the closed form then fits it exactly,
// and the solution must be refused for that view.
TEST(Failures, PhantomEllipseBehindACamera) {
  std::mt19937_64 rng(10);
  const Ellipsoid gt = test::RandomObject(rng);
  Track t = test::RingTrack(gt, 6, rng);
  Observation& o = t.views[2];
  const Eigen::Vector3d eye = gt.center + Eigen::Vector3d(0, 300, 100);
  o.camera = LookAt(eye, eye + (eye - gt.center), test::TestIntrinsics());  // facing away
  ASSERT_EQ(ProjectEllipsoid(gt, o.camera).status, ProjectionStatus::kBehindCamera);
  o.ellipse = test::ExactEllipse(gt, o.camera);  // the phantom
  o.offsets = OffsetsFromEllipse(*o.ellipse, *o.q);
  const EstimateOutcome out = Estimate(EstimationMethod::kEllipsePlus, t);
  EXPECT_FALSE(out.ok);
  EXPECT_NE(out.reason.find("not in front of view 2"), std::string::npos) << out.reason;
}

// Truncated boxes: one box cut by the image border; the truncation-aware
// bbox-plus still recovers the object, as the clipped box model explains it.
TEST(BboxPlus, TruncatedBoxes) {
  std::mt19937_64 rng(12);
  const Ellipsoid gt = test::RandomObject(rng);
  Track t = test::RingTrack(gt, 10, rng);
  int truncated = 0;
  for (Observation& o : t.views) {
    // Shift the principal point so the object runs off the left border.
    if (o.im_id % 3 != 0) continue;
    const Ellipse e0 = *o.ellipse;
    o.camera.K(0, 2) += -e0.cx + 0.3 * BoundingBox(e0)(2) / 2;
    const Ellipse e = test::ExactEllipse(gt, o.camera);
    Eigen::Vector4d b = BoundingBox(e);  // continuous
    ASSERT_LT(b(0), -0.5);
    b(2) += b(0) + 0.5;  // clipped at the image's left edge, u = -0.5
    b(0) = -0.5;
    o.ellipse = e;
    o.bbox = test::BopBox(b);
    o.offsets = OffsetsFromEllipse(e, *o.q);
    ++truncated;
  }
  ASSERT_GT(truncated, 2);
  const EstimateOutcome out = Estimate(EstimationMethod::kBboxPlus, t);
  ASSERT_TRUE(out.ok) << out.reason;
  EXPECT_GE(O3d(gt, out.ellipsoid), 99.0);
  // Without the image size the clipped boxes are taken as tangent: worse.
  Track blind = t;
  blind.width = blind.height = 0;
  const EstimateOutcome naive = Estimate(EstimationMethod::kBboxPlus, blind);
  if (naive.ok) {
    EXPECT_LT(O3d(gt, naive.ellipsoid), O3d(gt, out.ellipsoid));
  }
}

TEST(EstimateAll, SameResultWithAnyThreadCount) {
  std::mt19937_64 rng(13);
  std::vector<Track> tracks;
  for (int i = 0; i < 12; ++i) {
    Track t = test::RingTrack(test::RandomObject(rng), 8, rng);
    std::normal_distribution<double> N(0, 0.02);
    for (Observation& o : t.views) {
      for (double& d : *o.offsets) d += N(rng);
    }
    t.inst_id = i;
    tracks.push_back(t);
  }
  std::vector<EstimateOutcome> one, many;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    one = EstimateAll(EstimationMethod::kEVarKl, tracks);
  }
  many = EstimateAll(EstimationMethod::kEVarKl, tracks);
  ASSERT_EQ(one.size(), many.size());
  for (size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one[i].ok, many[i].ok);
    EXPECT_EQ(one[i].ellipsoid.center, many[i].ellipsoid.center);
    EXPECT_EQ(one[i].ellipsoid.axes, many[i].ellipsoid.axes);
    EXPECT_EQ(one[i].ellipsoid.R, many[i].ellipsoid.R);
  }
}

TEST(Methods, NamesRoundTrip) {
  for (EstimationMethod m : AllEstimationMethods()) {
    EXPECT_EQ(ParseEstimationMethod(ToString(m)), m);
  }
  EXPECT_FALSE(ParseEstimationMethod("evar"));
}

}  // namespace
}  // namespace occ
