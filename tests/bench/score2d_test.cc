// 2D metrics against answers worked out by hand, and against a brute-force
// reference written here independently of bench/score2d.cc.
#include "bench/score2d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "geometry/iou.h"
#include "tests/bench/score2d_items.h"

namespace occ {
namespace {

using test::Det;
using test::Gt;

const Ellipse kA{50, 50, 20, 10, 0}, kB{200, 50, 20, 10, 0.5}, kFar{400, 300, 15, 15, 0};

TEST(Score2dHand, ApOfTpFpTp) {
  // Recall/precision after each detection: (1/2, 1), (1/2, 1/2), (1, 2/3).
  // Monotone precision: 1 for recalls 0..0.50 (51 points), 2/3 for
  // 0.51..1 (50 points): AP = (51 + 50 * 2/3) / 101 = 253/303.
  const std::vector<GtItem> gts = {Gt(0, 1, kA), Gt(0, 1, kB)};
  const std::vector<Detection> dets = {Det(0, 1, kA, 0.9), Det(0, 1, kFar, 0.8),
                                       Det(0, 1, kB, 0.7)};
  const Metrics2d m = Evaluate2d(gts, dets, 1, 0, 1);
  EXPECT_NEAR(m.AP_star, 100.0 * 253 / 303, 1e-9);
  EXPECT_NEAR(m.AP80, 100.0 * 253 / 303, 1e-9);
  EXPECT_EQ(m.gts, 2);
  EXPECT_EQ(m.classes, 1);
}

TEST(Score2dHand, TiesInScoreKeepFileOrder) {
  const std::vector<GtItem> gts = {Gt(0, 1, kA)};
  // FP first: precision (0, 1/2) -> monotone 1/2 everywhere: AP 50.
  EXPECT_NEAR(Evaluate2d(gts, {Det(0, 1, kFar, 0.5), Det(0, 1, kA, 0.5)}, 1, 0, 1).AP_star, 50,
              1e-12);
  // TP first: recall 1 at precision 1: AP 100.
  EXPECT_NEAR(Evaluate2d(gts, {Det(0, 1, kA, 0.5), Det(0, 1, kFar, 0.5)}, 1, 0, 1).AP_star, 100,
              1e-12);
  // Across images, ties go in image order.
  const std::vector<GtItem> two = {Gt(1, 1, kA)};
  EXPECT_NEAR(Evaluate2d(two, {Det(1, 1, kA, 0.5), Det(0, 1, kFar, 0.5)}, 2, 0, 1).AP_star, 50,
              1e-12);
}

TEST(Score2dHand, AveragedOverClassesAndDuplicatesAreFalsePositives) {
  // Class 1: AP 100. Class 2: a duplicate ranked first is matched (it is
  // the GT's best), the second is a FP: AP 100 still; a class-2 GT missed
  // entirely: AP 0 -> mean 50 over classes 1 and 3.
  const std::vector<GtItem> gts = {Gt(0, 1, kA), Gt(0, 3, kB)};
  const std::vector<Detection> dets = {Det(0, 1, kA, 0.9), Det(0, 1, kA, 0.8)};
  const Metrics2d m = Evaluate2d(gts, dets, 1, 0, 1);
  EXPECT_NEAR(m.AP_star, 50, 1e-12);
  EXPECT_EQ(m.classes, 2);
}

TEST(Score2dHand, GtOutsideBinIsIgnoredNotMissed) {
  const std::vector<GtItem> gts = {Gt(0, 1, kA, 0.9), Gt(0, 1, kB, 0.2)};
  Ellipse poor = kB;  // overlaps kB with IoU < 0.7
  poor.cx += 8;
  ASSERT_LT(EllipseIoU(poor, kB), 0.7);
  ASSERT_GT(EllipseIoU(poor, kB), 0);
  std::vector<Detection> dets = {Det(0, 1, kB, 0.95), Det(0, 1, poor, 0.9), Det(0, 1, kA, 0.8)};
  // Bin [0.5, 1]: kB is ignored; the detection matched to it and the poor
  // one that overlaps it most are ignored too: AP 100 (as FPs: 1/3).
  const Metrics2d hi = Evaluate2d(gts, dets, 1, 0.5, 1.0);
  EXPECT_EQ(hi.gts, 1);
  EXPECT_NEAR(hi.AP_star, 100, 1e-12);
  // Bin [0, 0.5): kA is ignored, kB matched first: AP 100; the poor
  // detection is a FP after it, which does not lower AP.
  const Metrics2d lo = Evaluate2d(gts, dets, 1, 0, 0.5);
  EXPECT_EQ(lo.gts, 1);
  EXPECT_NEAR(lo.AP_star, 100, 1e-12);
  // Overall: the poor detection is a FP between two TPs.
  EXPECT_NEAR(Evaluate2d(gts, dets, 1, 0, 1).AP_star, 100.0 * 253 / 303, 1e-9);
  // No GT in a bin: undefined.
  EXPECT_TRUE(std::isnan(Evaluate2d(gts, dets, 1, 0.3, 0.5).AP_star));
}

TEST(Score2dHand, MissRateFromTheCurveStart) {
  // FP then TP, one GT, one image: FPPI 1 after each; below FPPI 1 only the
  // start (miss rate 1) is available, at 10^0 the miss rate is 0 -> 1e-10:
  // exp(log(1e-10) / 9) = 10^(-10/9).
  const std::vector<GtItem> gts = {Gt(0, 1, kA)};
  const Metrics2d m = Evaluate2d(gts, {Det(0, 1, kFar, 0.9), Det(0, 1, kA, 0.8)}, 1, 0, 1);
  EXPECT_NEAR(m.MR80, 100 * std::pow(10.0, -10.0 / 9), 1e-9);
  // TP then FP with two GTs: miss rate 1/2 from FPPI 0 on.
  const std::vector<GtItem> two = {Gt(0, 1, kA), Gt(0, 1, kB)};
  EXPECT_NEAR(Evaluate2d(two, {Det(0, 1, kA, 0.9), Det(0, 1, kFar, 0.8)}, 4, 0, 1).MR_star, 50,
              1e-9);
  // One TP over 100 images with 3 FPs first: FPPI 0.03 before the TP:
  // refs 10^-2 and 10^-1.75 (< 0.03) see miss rate 1; the others see 0.
  std::vector<Detection> d = {Det(1, 1, kFar, 0.99), Det(2, 1, kFar, 0.98), Det(3, 1, kFar, 0.97),
                              Det(0, 1, kA, 0.5)};
  EXPECT_NEAR(Evaluate2d(gts, d, 100, 0, 1).MR80, 100 * std::exp(7 * std::log(1e-10) / 9), 1e-9);
}

TEST(Score2dHand, AngleThresholds) {
  // A near-circular ellipse turned by 30 degrees keeps IoU >= 0.7: it passes
  // the 45 and 35 degree thresholds only: APtheta* = (100 + 100) / 5.
  const Ellipse g{100, 100, 20, 17, 0};
  Ellipse d = g;
  d.theta = 30 * kPi / 180;
  ASSERT_GE(EllipseIoU(g, d), 0.7);
  const Metrics2d m = Evaluate2d({Gt(0, 1, g)}, {Det(0, 1, d, 1)}, 1, 0, 1);
  EXPECT_NEAR(m.APtheta_star, 40, 1e-12);
  ASSERT_EQ(m.ap_theta.size(), 5u);
  EXPECT_EQ(m.ap_theta[1], 100);
  EXPECT_EQ(m.ap_theta[2], 0);
  // Axis angles have period pi: 179 degrees is 1 degree away.
  Ellipse e = g;
  e.theta = WrapAxisAngle(179 * kPi / 180);
  EXPECT_NEAR(Evaluate2d({Gt(0, 1, g)}, {Det(0, 1, e, 1)}, 1, 0, 1).APtheta_star, 100, 1e-12);
}

// ---- Brute-force reference -------------------------------------------------

struct RefResult {
  double ap, mr;
};

RefResult Reference(const std::vector<GtItem>& gts, const std::vector<Detection>& dets, int images,
                    double lo, double hi, double iou_t, double angle_t) {
  auto counted = [&](const GtItem& g) {
    return g.visib_fract >= lo && (g.visib_fract < hi || (hi >= 1 && g.visib_fract <= 1));
  };
  auto passes = [&](const Detection& d, const GtItem& g) {
    if (d.im_id != g.im_id || d.obj_id != g.obj_id) return false;
    const double iou = EllipseIoU(*d.ellipse, g.ellipse);
    const double ang =
        std::abs(RectifiedAngleDifference(g.ellipse.theta, d.ellipse->theta)) * 180 / kPi;
    return iou >= iou_t && ang <= angle_t;
  };
  std::vector<int> classes;
  for (const GtItem& g : gts)
    if (counted(g)) classes.push_back(g.obj_id);
  std::sort(classes.begin(), classes.end());
  classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
  double ap_sum = 0, mr_sum = 0;
  for (int c : classes) {
    // 0 FP, 1 TP, 2 ignored, per detection; order by (-score, image, file).
    std::vector<int> order;
    for (int i = 0; i < int(dets.size()); ++i)
      if (dets[i].obj_id == c) order.push_back(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      if (dets[a].score != dets[b].score) return dets[a].score > dets[b].score;
      if (dets[a].im_id != dets[b].im_id) return dets[a].im_id < dets[b].im_id;
      return a < b;
    });
    std::vector<bool> used(gts.size(), false);
    std::vector<int> state;
    for (int i : order) {
      int pick = -1;
      for (int pass = 0; pass < 2 && pick < 0; ++pass) {  // counted, then ignored
        double best = -1;
        for (int j = 0; j < int(gts.size()); ++j) {
          if (used[j] || counted(gts[j]) != (pass == 0) || !passes(dets[i], gts[j])) continue;
          const double q = EllipseIoU(*dets[i].ellipse, gts[j].ellipse);
          if (q >= best) {
            best = q;
            pick = j;
          }
        }
      }
      if (pick >= 0) {
        used[pick] = true;
        state.push_back(counted(gts[pick]) ? 1 : 2);
        continue;
      }
      int top = -1;
      double top_iou = 0;
      for (int j = 0; j < int(gts.size()); ++j) {
        if (gts[j].im_id != dets[i].im_id || gts[j].obj_id != c) continue;
        const double q = EllipseIoU(*dets[i].ellipse, gts[j].ellipse);
        if (q > top_iou) {
          top_iou = q;
          top = j;
        }
      }
      state.push_back(top >= 0 && !counted(gts[top]) ? 2 : 0);
    }
    int npig = 0;
    for (const GtItem& g : gts) npig += g.obj_id == c && counted(g);
    std::vector<double> rec = {0}, prec = {1}, fppi = {0};
    int tp = 0, fp = 0;
    std::vector<double> R, P;
    for (int s : state) {
      if (s == 2) continue;
      (s == 1 ? tp : fp)++;
      R.push_back(double(tp) / npig);
      P.push_back(double(tp) / (tp + fp));
      rec.push_back(double(tp) / npig);
      fppi.push_back(double(fp) / images);
    }
    double ap = 0;
    for (int k = 0; k <= 100; ++k) {
      double best = 0;
      for (size_t i = 0; i < R.size(); ++i)
        if (R[i] >= k / 100.0) best = std::max(best, P[i]);
      ap += best;
    }
    ap_sum += 100 * ap / 101;
    double logs = 0;
    for (int k = 0; k < 9; ++k) {
      const double ref = std::pow(10.0, -2 + 0.25 * k);
      double best_rec = 0;
      for (size_t i = 0; i < rec.size(); ++i)
        if (fppi[i] <= ref) best_rec = std::max(best_rec, rec[i]);
      logs += std::log(std::max(1 - best_rec, 1e-10));
    }
    mr_sum += 100 * std::exp(logs / 9);
  }
  return {ap_sum / classes.size(), mr_sum / classes.size()};
}

TEST(Score2dReference, AgreesOnRandomSets) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> N(0, 1);
  for (int trial = 0; trial < 25; ++trial) {
    std::vector<GtItem> gts;
    std::vector<Detection> dets;
    const int images = 2 + trial % 3;
    for (int im = 0; im < images; ++im) {
      const int n = 1 + int(U(rng) * 5);
      for (int k = 0; k < n; ++k) {
        Ellipse e = Canonical({100 + 400 * U(rng), 100 + 300 * U(rng), 10 + 30 * U(rng),
                               6 + 20 * U(rng), kPi * (U(rng) - 0.5)});
        const int obj = 1 + int(U(rng) * 2);
        gts.push_back(Gt(im, obj, e, U(rng)));
        const int copies = int(U(rng) * 3);  // 0, 1 or 2 detections
        for (int c = 0; c < copies; ++c) {
          const double s = 0.03 + 0.1 * U(rng);
          Ellipse d = Canonical({e.cx + s * e.a * N(rng), e.cy + s * e.a * N(rng),
                                 e.a * std::exp(s * N(rng)), e.b * std::exp(s * N(rng)),
                                 e.theta + 2 * s * N(rng)});
          dets.push_back(Det(im, U(rng) < 0.9 ? obj : 3 - obj, d, U(rng)));
        }
      }
      for (int f = 0; f < 2; ++f) {
        dets.push_back(
            Det(im, 1 + int(U(rng) * 2), {600 * U(rng), 450 * U(rng), 15, 10, 0}, U(rng)));
      }
    }
    for (auto [lo, hi] : {std::pair<double, double>{0, 1}, {0.3, 0.6}, {0.6, 1}}) {
      const Metrics2d m = Evaluate2d(gts, dets, images, lo, hi);
      if (m.classes == 0) continue;
      const double ious[5] = {0.7, 0.75, 0.8, 0.85, 0.9};
      for (int t = 0; t < 5; ++t) {
        const RefResult r = Reference(gts, dets, images, lo, hi, ious[t], 1e9);
        EXPECT_NEAR(m.ap[t], r.ap, 1e-9) << trial << " " << lo << " " << t;
        EXPECT_NEAR(m.mr[t], r.mr, 1e-9) << trial << " " << lo << " " << t;
      }
      const double angles[5] = {45, 35, 25, 15, 5};
      for (int t = 0; t < 5; ++t) {
        const RefResult r = Reference(gts, dets, images, lo, hi, 0.7, angles[t]);
        EXPECT_NEAR(m.ap_theta[t], r.ap, 1e-9) << trial << " " << t;
      }
    }
  }
}

}  // namespace
}  // namespace occ
