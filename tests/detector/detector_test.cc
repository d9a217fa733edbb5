// Detector components against independent truth: silhouette classification
// and the constrained fit on rendered ellipses with a nearer occluder, the KL
// losses' minimisers, training that recovers a known noise model, the
// oracle's noise, and the model file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "detector/ellipse_fit.h"
#include "detector/methods.h"
#include "detector/oracle.h"
#include "detector/silhouette.h"
#include "detector/unc_model.h"
#include "geometry/iou.h"
#include "util/error.h"

namespace occ {
namespace {

// An image with the ellipse e as instance 0 at depth 500 mm, a nearer
// rectangle [rx0, rx1) x [ry0, ry1) as instance 1 at 300 mm, background
// without depth.
ImageInput Render(const Ellipse& e, int rx0, int rx1, int ry0, int ry1, int W = 200, int H = 150) {
  ImageInput in;
  in.width = W;
  in.height = H;
  in.K << 500, 0, W / 2.0, 0, 500, H / 2.0, 0, 0, 1;
  in.depth_mm.assign(W * H, 0);
  in.label.assign(W * H, -1);
  in.masks.resize(2);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const int p = v * W + u;
      if (u >= rx0 && u < rx1 && v >= ry0 && v < ry1) {
        in.label[p] = 1;
        in.depth_mm[p] = 300;
      } else if (ImplicitValue(e, Eigen::Vector2d(u, v)) <= 0) {
        in.label[p] = 0;
        in.depth_mm[p] = 500;
      }
    }
  }
  for (int k = 0; k < 2; ++k) {
    InstanceMask& m = in.masks[k];
    m.gt_index = m.inst_id = k;
    m.obj_id = 1;
    m.x0 = W;
    m.y0 = H;
    for (int p = 0; p < W * H; ++p) {
      if (in.label[p] != k) continue;
      m.pixels.push_back(p);
      m.x0 = std::min(m.x0, p % W);
      m.x1 = std::max(m.x1, p % W);
      m.y0 = std::min(m.y0, p / W);
      m.y1 = std::max(m.y1, p / W);
    }
  }
  return in;
}

const Ellipse kTruth{90, 70, 45, 25, 0.4};

TEST(Silhouette, SplitsFreeOccludedAndBorderEdges) {
  // Occluder over the right part; the ellipse is cut by no border here.
  const ImageInput in = Render(kTruth, 100, 200, 0, 150);
  const Silhouette s = AnalyseSilhouette(in, 0);
  ASSERT_GT(s.free.size(), 50u);
  ASSERT_GT(s.occluded.size(), 20u);
  EXPECT_TRUE(s.border.empty());
  for (const auto& p : s.free) EXPECT_LT(std::abs(RadialDistance(kTruth, p)), 1.0);
  for (const auto& p : s.occluded) EXPECT_NEAR(p.x(), 99.5, 1e-12);
  EXPECT_DOUBLE_EQ(s.median_depth_mm, 500);
  // The occluder's own boundary against the farther ellipse is free.
  const Silhouette o = AnalyseSilhouette(in, 1);
  EXPECT_TRUE(o.occluded.empty());
  // Shifted left out of the image: border edges at u = -0.5.
  Ellipse left = kTruth;
  left.cx = 20;
  const Silhouette b = AnalyseSilhouette(Render(left, 300, 300, 0, 0), 0);
  ASSERT_FALSE(b.border.empty());
  for (const auto& p : b.border) EXPECT_TRUE(p.x() == -0.5 || p.y() == -0.5);
}

// The bbox and maskfit confidence: (free + 1) / (edges + 2) of the mask's
// boundary. A 40 x 60 rectangle in front of everything has 2 (40 + 60) free
// edges; the ellipse scores less occluded by it, or cut by the image border,
// than alone.
TEST(DetectorScore, BboxAndMaskfitRankByTheFreeShareOfTheBoundary) {
  const ImageInput front = Render(kTruth, 100, 140, 40, 100);
  for (Method m : {Method::kBbox, Method::kMaskfit}) {
    SCOPED_TRACE(MethodName(m));
    auto score = [&](const ImageInput& in, int k) {
      const std::optional<Detection> d = DetectInstance(in, k, m, nullptr);
      EXPECT_TRUE(d.has_value());
      return d ? d->score : -1.0;
    };
    EXPECT_DOUBLE_EQ(score(front, 1), 201.0 / 202.0);
    const double alone = score(Render(kTruth, 300, 300, 0, 0), 0);
    const double occluded = score(front, 0);
    Ellipse left = kTruth;
    left.cx = 20;
    const double cut = score(Render(left, 300, 300, 0, 0), 0);
    EXPECT_GT(alone, 0.99);  // every edge free: (n + 1) / (n + 2), n > 100
    EXPECT_LT(alone, 1);
    EXPECT_LT(occluded, alone - 0.1);
    EXPECT_LT(cut, alone - 0.1);
    EXPECT_GT(cut, 0);
  }
}

TEST(EllipseFit, RecoversTheOccludedEllipseAndCoversTheMask) {
  for (int cut : {125, 110, 100}) {
    const ImageInput in = Render(kTruth, cut, 200, 0, 150);
    const Silhouette s = AnalyseSilhouette(in, 0);
    const EllipseFit f = FitVisibleEllipse(s);
    EXPECT_TRUE(f.fitted);
    const double iou_fit = EllipseIoU(f.ellipse, kTruth);
    const double iou_mvee = EllipseIoU(f.mvee, kTruth);
    EXPECT_GT(iou_fit, 0.93) << cut;
    // Lightly occluded, the MVEE is nearly the ellipse already; below, the
    // fit must be much better.
    if (cut < 120) {
      EXPECT_GT(iou_fit, iou_mvee + 0.05) << cut;
    }
    std::printf("cut %d: IoU fit %.4f mvee %.4f\n", cut, iou_fit, iou_mvee);
    for (const auto& c : s.region_points) EXPECT_LE(ImplicitValue(f.ellipse, c), 0);
    for (const auto& c : s.region_points) EXPECT_LE(ImplicitValue(f.mvee, c), 0);
  }
  // Unoccluded: the fit and the truth agree to the half pixel that covering
  // the edge midpoints costs (IoU 45 * 25 / (45.5 * 25.5) = 0.97).
  const EllipseFit full = FitVisibleEllipse(AnalyseSilhouette(Render(kTruth, 0, 0, 0, 0), 0));
  EXPECT_GT(EllipseIoU(full.ellipse, kTruth), 0.96);
}

TEST(KlLoss, MinimisersAndDerivatives) {
  // Eq. 6 at fixed e (|e| <= 1): minimised at alpha = log(e^2).
  for (double e : {0.01, 0.3, -0.8}) {
    const double a = std::log(e * e);
    EXPECT_NEAR(OffsetKlLoss(e, a).d_alpha, 0, 1e-12);
    EXPECT_LT(OffsetKlLoss(e, a).value, OffsetKlLoss(e, a + 0.1).value);
    EXPECT_LT(OffsetKlLoss(e, a).value, OffsetKlLoss(e, a - 0.1).value);
  }
  // Smooth L1 part: e^-alpha (|e| - 1/2) + alpha / 2, minimised at
  // alpha = log(2 |e| - 1); continuous at |e| = 1.
  EXPECT_NEAR(OffsetKlLoss(3, std::log(5.0)).d_alpha, 0, 1e-12);
  EXPECT_NEAR(OffsetKlLoss(1 + 1e-12, 0.3).value, OffsetKlLoss(1, 0.3).value, 1e-9);
  // Derivatives against central differences.
  for (double e : {-2.0, -0.4, 0.2, 1.7}) {
    const double a = 0.7, h = 1e-6;
    EXPECT_NEAR(OffsetKlLoss(e, a).d_e,
                (OffsetKlLoss(e + h, a).value - OffsetKlLoss(e - h, a).value) / (2 * h), 1e-6);
    EXPECT_NEAR(OffsetKlLoss(e, a).d_alpha,
                (OffsetKlLoss(e, a + h).value - OffsetKlLoss(e, a - h).value) / (2 * h), 1e-6);
    EXPECT_NEAR(ObservationKlLoss(std::abs(e), a).d_alpha,
                (ObservationKlLoss(std::abs(e), a + h).value -
                 ObservationKlLoss(std::abs(e), a - h).value) /
                    (2 * h),
                1e-6);
  }
  // Eq. 8 for d <= 1: minimised at alpha_d = log(d^2), i.e. sigma_obs = d.
  EXPECT_NEAR(ObservationKlLoss(0.2, std::log(0.04)).d_alpha, 0, 1e-12);
}

TEST(Training, RecoversAKnownHeteroscedasticNoiseModel) {
  // Errors of offset j: mean 0.01 * f2, standard deviation 0.02 exp(0.5 f1),
  // f1, f2 standard normal; the other features are noise.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> N(0, 1);
  std::vector<TrainingSample> samples(4000);
  for (TrainingSample& t : samples) {
    t.features[0] = 1;
    for (int k = 1; k < kNumFeatures; ++k) t.features[k] = N(rng);
    t.q = Square{100, 100, 80};
    t.gt_ellipse = Ellipse{100, 100, 40, 30, 0.1};
    t.gt = OffsetsFromEllipse(t.gt_ellipse, t.q);
    for (int j = 0; j < 6; ++j) {
      t.fit[j] = t.gt[j] - (0.01 * t.features[2] + 0.02 * std::exp(0.5 * t.features[1]) * N(rng));
    }
  }
  const UncModel m = TrainUncModel(samples);
  double worst_sigma = 0, worst_corr = 0;
  int inside = 0, total = 0;
  for (double f1 : {-1.5, 0.0, 1.5}) {
    for (double f2 : {-1.0, 1.0}) {
      Features f{};
      f[0] = 1;
      f[1] = f1;
      f[2] = f2;
      for (int k = 3; k < kNumFeatures; ++k) f[k] = m.mean[k];
      const UncPrediction p = PredictUnc(m, f, Offsets{});
      for (int j = 0; j < 4; ++j) {  // dtheta and ds are wrapped or clamped
        worst_sigma =
            std::max(worst_sigma, std::abs(std::log(p.sigma[j] / (0.02 * std::exp(0.5 * f1)))));
        worst_corr = std::max(worst_corr, std::abs(p.offsets[j] - 0.01 * f2));
      }
    }
  }
  EXPECT_LT(worst_sigma, 0.12);  // sigma within about 12%
  EXPECT_LT(worst_corr, 0.003);
  for (const TrainingSample& t : samples) {
    const UncPrediction p = PredictUnc(m, t.features, t.fit);
    const auto e = OffsetErrors(t.gt, p.offsets);
    inside += std::abs(e[kDx]) <= p.sigma[kDx];
    ++total;
  }
  EXPECT_NEAR(double(inside) / total, 0.6827, 0.03);
}

TEST(Training, ModelFileRoundTripAndRefusals) {
  UncModel m = DefaultUncModel();
  m.correction[2][3] = 0.125;
  const std::string text = EncodeModel(m);
  const UncModel r = DecodeModel(text, "m.json");
  EXPECT_EQ(r.correction[2][3], 0.125);
  EXPECT_EQ(EncodeModel(r), text);
  std::string bad = text;
  bad.replace(bad.find("free_share"), 10, "free_sharX");
  try {
    DecodeModel(bad, "m.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.field(), "features");
  }
}

SceneAnnotations OracleScene(double visib) {
  SceneAnnotations s;
  s.camera[0] = ImageCamera{};
  s.gt[0] = {GtPose{}};
  GtInfo info;
  info.bbox_visib = {60, 50, 50, 40};
  info.px_count_visib = 1000;
  info.visib_fract = visib;
  s.gt_info[0] = {info};
  GtEllipse e;
  e.inst_id = 0;
  e.ellipse = Ellipse{90, 70, 45, 25, 0.4};
  e.q = SquareFromBox({60, 50, 50, 40});
  e.visib_fract = visib;
  s.gt_ellipse[0] = {e};
  return s;
}

TEST(Oracle, NoiseZeroIsExactAndNoiseIsSeededAndGrowsAsVisibilityFalls) {
  const SceneAnnotations s = OracleScene(0.5);
  const std::vector<Detection> exact = OracleDetections(s, 0, 0, 0, 7);
  ASSERT_EQ(exact.size(), 1u);
  EXPECT_EQ(exact[0].ellipse->cx, 90);
  EXPECT_EQ(exact[0].ellipse->theta, 0.4);
  EXPECT_EQ(*exact[0].sigma_obs, 0);
  for (double v : *exact[0].sigma) EXPECT_EQ(v, 0);
  EXPECT_EQ(*exact[0].inst_id, 0);
  const auto a = OracleDetections(s, 0, 0, 1, 7), b = OracleDetections(s, 0, 0, 1, 7),
             c = OracleDetections(s, 0, 0, 1, 8);
  EXPECT_EQ(a[0].ellipse->cx, b[0].ellipse->cx);
  EXPECT_NE(a[0].ellipse->cx, c[0].ellipse->cx);
  EXPECT_NEAR(OracleSigma(1, 1)[kDx], 0.01, 1e-15);
  EXPECT_NEAR(OracleSigma(1, 0)[kDx], 0.04, 1e-15);
  EXPECT_GT(OracleSigma(2, 0.2)[kDa], OracleSigma(2, 0.8)[kDa]);
  // The reported sigmas are the noise's: over many seeds the dx errors have
  // that standard deviation (within 5%).
  double sum2 = 0;
  const int n = 2000;
  const Offsets gt = OffsetsFromEllipse(*s.gt_ellipse.at(0)[0].ellipse, *a[0].q);
  for (int seed = 0; seed < n; ++seed) {
    const Detection d = OracleDetections(s, 0, 0, 1, seed)[0];
    const double e = (*d.offsets)[kDx] - gt[kDx];
    sum2 += e * e;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n) / (*a[0].sigma)[kDx], 1, 0.05);
}

}  // namespace
}  // namespace occ
