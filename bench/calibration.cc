#include "bench/calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>

#include "dataset/estimates_file.h"
#include "dataset/models.h"
#include "dataset/scene_io.h"
#include "geometry/offsets.h"
#include "util/error.h"

namespace occ {
namespace {

std::vector<double> AverageRanks(const std::vector<double>& x) {
  std::vector<int> idx(x.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return x[a] < x[b]; });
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

// |z_g - z_p| per offset, dtheta rectified by eq. 3.
std::array<double, 6> OffsetErrors(const Ellipse& truth, const Detection& det) {
  const Offsets gt = OffsetsFromEllipse(truth, *det.q);
  std::array<double, 6> e;
  for (int j = 0; j < 6; ++j) {
    e[j] = j == kDtheta ? RectifiedThetaOffsetDifference(gt[j], (*det.offsets)[j])
                        : gt[j] - (*det.offsets)[j];
    e[j] = std::abs(e[j]);
  }
  return e;
}

}  // namespace

double SpearmanCorrelation(const std::vector<double>& x, const std::vector<double>& y) {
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

Calibration CalibrateDetections(const std::vector<GtItem>& gts, const std::vector<Detection>& dets,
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
      const std::array<double, 6> e = OffsetErrors(truth, det);
      for (int j = 0; j < 6; ++j) inside[j] += e[j] <= (*det.sigma)[j];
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

std::vector<std::array<double, 6>> NormalisedOffsetErrors(const std::vector<GtItem>& gts,
                                                          const std::vector<Detection>& dets,
                                                          double match_iou,
                                                          std::vector<int>* det_index) {
  std::vector<std::array<double, 6>> out;
  if (det_index) det_index->clear();
  for (const auto& [d, g] : MatchDetections(gts, dets, match_iou)) {
    const Detection& det = dets[d];
    if (!det.q || !det.offsets || !det.sigma) continue;
    std::array<double, 6> e = OffsetErrors(gts[g].ellipse, det);
    for (int j = 0; j < 6; ++j) e[j] /= (*det.sigma)[j];
    out.push_back(e);
    if (det_index) det_index->push_back(d);
  }
  return out;
}

std::array<double, 6> CoverageScales(const std::vector<std::array<double, 6>>& errors,
                                     double coverage) {
  if (!(coverage > 0 && coverage < 1)) {
    throw BadInput("", "coverage", "expected a share in (0, 1)");
  }
  std::array<double, 6> s;
  s.fill(1.0);
  if (errors.empty()) return s;
  // The k-th smallest, k = ceil(coverage n): then k of n are <= it.
  const size_t n = errors.size();
  const size_t k =
      std::max<size_t>(1, std::min(n, static_cast<size_t>(std::ceil(coverage * n - 1e-9))));
  std::vector<double> col(n);
  for (int j = 0; j < 6; ++j) {
    for (size_t i = 0; i < n; ++i) col[i] = errors[i][j];
    std::nth_element(col.begin(), col.begin() + (k - 1), col.end());
    s[j] = col[k - 1];
    if (!(s[j] > 0) || !std::isfinite(s[j])) s[j] = 1.0;
  }
  return s;
}

Json FitSigmaScales(
    const std::vector<std::pair<std::filesystem::path, std::vector<Detection>>>& sets,
    double coverage) {
  std::map<std::string, std::vector<std::array<double, 6>>> by_category;
  for (const auto& [dir, dets_in] : sets) {
    const std::map<int, SceneAnnotations> scenes = ReadAllScenes(dir);
    const ModelCategories categories = ReadModelCategories(dir);
    std::vector<GtItem> gts = CollectGt2d(scenes);
    std::vector<Detection> dets = dets_in;
    for (const Detection& d : dets) {
      if (d.category.empty()) {
        throw BadInput(dir.string(), "detections",
                       "recalibration needs detections that carry a category");
      }
    }
    ToCategoryClasses(categories, &gts, &dets);
    std::vector<int> index;
    const auto errors = NormalisedOffsetErrors(gts, dets, 0.5, &index);
    for (size_t i = 0; i < errors.size(); ++i) {
      by_category[dets_in[index[i]].category].push_back(errors[i]);
    }
  }
  Json scale = Json::object(), matched = Json::object();
  for (const auto& [category, errors] : by_category) {
    const std::array<double, 6> s = CoverageScales(errors, coverage);
    scale[category] = std::vector<double>(s.begin(), s.end());
    matched[category] = errors.size();
  }
  return {{"coverage", coverage}, {"match_iou", 0.5}, {"sigma_scale", scale}, {"matched", matched}};
}

std::string FormatSigmaScales(const Json& fit) {
  std::string out;
  for (const auto& [category, f] : fit["sigma_scale"].items()) {
    // printf's "  %-10s (%d matched):", without a buffer to outgrow.
    out += "  " + category + std::string(category.size() < 10 ? 10 - category.size() : 0, ' ') +
           " (" + std::to_string(fit["matched"][category].get<int>()) + " matched):";
    for (const auto& x : f) {
      char buf[400];  // " %.3f" of any double
      std::snprintf(buf, sizeof buf, " %.3f", x.get<double>());
      out += buf;
    }
    out += "\n";
  }
  return out;
}

}  // namespace occ
