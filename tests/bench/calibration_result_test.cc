// Calibration shares and Spearman's rank correlation against hand-computed
// values; occbench-result/1 round trips and the reproducing command's quoting.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "bench/calibration.h"
#include "bench/result_file.h"
#include "util/error.h"

namespace occ {
namespace {

// A GT of image im_id (obj_id 1, one fixed ellipse) and its detection: the
// GT's offsets on the square of a fixed box with dx_error added to dx (the
// ellipse from those offsets), and standard deviations sigma.
void AddDxError(int im_id, double dx_error, const std::array<double, 6>& sigma,
                std::vector<GtItem>* gts, std::vector<Detection>* dets) {
  GtItem g;
  g.im_id = im_id;
  g.obj_id = 1;
  g.ellipse = Ellipse{100, 100, 40, 20, 0.2};
  gts->push_back(g);
  Detection d;
  d.im_id = im_id;
  d.obj_id = 1;
  d.bbox = {70, 80, 60, 40};
  d.q = SquareFromBox(d.bbox);
  Offsets o = OffsetsFromEllipse(g.ellipse, *d.q);
  o[kDx] += dx_error;
  d.offsets = o;
  d.ellipse = EllipseFromOffsets(o, *d.q);
  d.sigma = sigma;
  dets->push_back(d);
}

TEST(Calibration, SpearmanByHand) {
  // Ranks (1,2,3,4) against (1,3,2,4): 1 - 6 * 2 / (4 * 15) = 0.8.
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 3, 4}, {10, 30, 20, 40}), 0.8, 1e-12);
  // Ties take average ranks: (1.5, 1.5, 3) against (1, 2, 3): 1.5 / sqrt(3).
  EXPECT_NEAR(SpearmanCorrelation({5, 5, 7}, {1, 2, 3}), 1.5 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 3}, {3, 2, 1}), -1, 1e-12);
  EXPECT_TRUE(std::isnan(SpearmanCorrelation({1}, {1})));
  EXPECT_TRUE(std::isnan(SpearmanCorrelation({1, 1}, {1, 2})));
}

TEST(Calibration, SharesWithinOneSigma) {
  // Four GTs, each detected with its GT offsets plus a known dx error; the
  // sigmas put exactly 3 of the 4 errors inside one sigma for dx, all for
  // the other offsets (errors 0).
  std::vector<GtItem> gts;
  std::vector<Detection> dets;
  const double err[4] = {0.001, -0.002, 0.003, -0.004};
  for (int k = 0; k < 4; ++k) {
    AddDxError(k, err[k], {{0.0035, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9}}, &gts, &dets);
    dets.back().sigma_obs = std::abs(err[k]);
  }
  const Calibration c = CalibrateDetections(gts, dets);
  EXPECT_EQ(c.matched, 4);
  EXPECT_EQ(c.with_sigma, 4);
  EXPECT_DOUBLE_EQ(c.within_one_sigma[kDx], 0.75);
  for (int j = 1; j < 6; ++j) EXPECT_DOUBLE_EQ(c.within_one_sigma[j], 1) << j;
  // sigma_obs = |dx error|, and the divergence grows with it.
  EXPECT_NEAR(c.spearman, 1, 1e-12);
}

TEST(Calibration, NormalisedErrorsAndCoverageScales) {
  // Ten GTs detected with a dx error of k / 1000 (k = 1..10) and sigma
  // 0.002: the normalised dx errors are k / 2; the other offsets are exact.
  std::vector<GtItem> gts;
  std::vector<Detection> dets;
  for (int k = 1; k <= 10; ++k) AddDxError(k, k / 1000.0, {{0.002, 1, 1, 1, 1, 1}}, &gts, &dets);
  std::vector<int> index;
  const auto e = NormalisedOffsetErrors(gts, dets, 0.5, &index);
  ASSERT_EQ(e.size(), 10u);
  std::vector<double> dx;
  for (size_t i = 0; i < e.size(); ++i) {
    EXPECT_NEAR(e[i][kDx], (index[i] + 1) / 2.0, 1e-6) << i;
    for (int j = 1; j < 6; ++j) EXPECT_NEAR(e[i][j], 0, 1e-9);
  }
  // 0.68 of 10: the 7th smallest, 3.5; 0.5: the 5th, 2.5; 0.95: the 10th.
  EXPECT_NEAR(CoverageScales(e, 0.68)[kDx], 3.5, 1e-6);
  EXPECT_NEAR(CoverageScales(e, 0.5)[kDx], 2.5, 1e-6);
  EXPECT_NEAR(CoverageScales(e, 0.95)[kDx], 5.0, 1e-6);
  // Scaling every sigma by the factor puts that share within one sigma.
  const double f = CoverageScales(e, 0.68)[kDx];
  for (Detection& d : dets) (*d.sigma)[kDx] *= f;
  EXPECT_DOUBLE_EQ(CalibrateDetections(gts, dets).within_one_sigma[kDx], 0.7);
  // Exact offsets (errors 0) and no errors at all leave sigmas alone.
  EXPECT_EQ(CoverageScales(e, 0.68)[kDa], 1.0);
  EXPECT_EQ(CoverageScales({}, 0.68)[kDx], 1.0);
  EXPECT_THROW(CoverageScales(e, 1.0), Error);
  EXPECT_THROW(CoverageScales(e, 0.0), Error);
}

TEST(ResultFile, RoundTripAndRefusals) {
  ResultFile r;
  r.task = "detection2d";
  r.method = "maskfit";
  r.dataset = "abc";
  r.metrics = {{"AP_star", 51.5}, {"MR80", nullptr}};
  r.command = "occbench score --data d --out r.json";
  const std::string text = EncodeResult(r);
  const ResultFile s = DecodeResult(text, "r.json");
  EXPECT_EQ(EncodeResult(s), text);
  EXPECT_EQ(s.metrics["AP_star"], 51.5);
  EXPECT_TRUE(s.metrics["MR80"].is_null());
  r.metrics["AP80"] = std::nan("");
  EXPECT_THROW(EncodeResult(r), Error);
  std::string wrong = text;
  wrong.replace(wrong.find("detection2d"), 11, "detection9d");
  try {
    DecodeResult(wrong, "r.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "task");
  }
}

TEST(ResultFile, ShellCommandQuotesWhatAShellWouldSplit) {
  EXPECT_EQ(ShellCommand({"occbench", "score", "--data", "/tmp/a b", "--out", "it's.json", "--by",
                          "visibility"}),
            "occbench score --data '/tmp/a b' --out 'it'\\''s.json' --by "
            "visibility");
  EXPECT_EQ(ShellCommand({"x", ""}), "x ''");
}

}  // namespace
}  // namespace occ
