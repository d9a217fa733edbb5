#include "bench/calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "geometry/offsets.h"

namespace occ {
namespace {

std::vector<double> AverageRanks(const std::vector<double>& x) {
  std::vector<int> idx(x.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(),
                   [&](int a, int b) { return x[a] < x[b]; });
  std::vector<double> r(x.size());
  for (size_t i = 0; i < idx.size();) {
    size_t j = i;
    while (j + 1 < idx.size() && x[idx[j + 1]] == x[idx[i]]) ++j;
    const double rank = 0.5 * (i + j) + 1;
    for (size_t k = i; k <= j; ++k) r[idx[k]] = rank;
    i = j + 1;
  }
  return r;
}

}  // namespace

double SpearmanCorrelation(const std::vector<double>& x,
                           const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 2 || y.size() != n) return std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> rx = AverageRanks(x), ry = AverageRanks(y);
  const double mean = (n + 1) / 2.0;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  if (sxx == 0 || syy == 0) return std::numeric_limits<double>::quiet_NaN();
  return sxy / std::sqrt(sxx * syy);
}

Calibration CalibrateDetections(const std::vector<GtItem>& gts,
                                const std::vector<Detection>& dets,
                                double match_iou) {
  Calibration c;
  c.match_iou = match_iou;
  std::array<int, 6> inside{};
  std::vector<double> sig, div;
  double div_sum = 0;
  for (const auto& [d, g] : MatchDetections(gts, dets, match_iou)) {
    ++c.matched;
    const Detection& det = dets[d];
    if (!det.q) continue;
    const Ellipse& truth = gts[g].ellipse;
    if (det.offsets && det.sigma) {
      ++c.with_sigma;
      const Offsets gt = OffsetsFromEllipse(truth, *det.q);
      for (int j = 0; j < 6; ++j) {
        double e = gt[j] - (*det.offsets)[j];
        if (j == kDtheta) {
          e = RectifiedThetaOffsetDifference(gt[j], (*det.offsets)[j]);
        }
        if (std::abs(e) <= (*det.sigma)[j]) ++inside[j];
      }
    }
    if (det.sigma_obs) {
      ++c.with_sigma_obs;
      sig.push_back(*det.sigma_obs);
      div.push_back(NormalisedDivergence(truth, DetectionEllipse(det), *det.q));
      div_sum += div.back();
    }
  }
  for (int j = 0; j < 6; ++j) {
    c.within_one_sigma[j] = c.with_sigma ? double(inside[j]) / c.with_sigma : 0;
  }
  c.spearman = SpearmanCorrelation(sig, div);
  c.mean_divergence = div.empty() ? 0 : div_sum / div.size();
  return c;
}

}  // namespace occ
