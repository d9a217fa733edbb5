// Calibration of predicted uncertainties (issue 4): detections matched to GTs
// (MatchDetections at IoU >= 0.5, nothing ignored) that report offsets on Q
// and sigmas. Per offset, the share of detections whose error |z_g - z_p|
// (the GT's offsets on the detection's Q, dtheta rectified by eq. 3) is at
// most the predicted sigma; and Spearman's rank correlation (average ranks
// for ties) between sigma_obs and the actual divergence (eq. 4 then eq. 8 on
// the detection's Q).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "bench/score2d.h"
#include "dataset/json_util.h"

namespace occ {

struct Calibration {
  double match_iou = 0.5;
  int matched = 0;                           // matched detections
  int with_sigma = 0;                        // ... reporting offsets, Q and sigma
  std::array<double, 6> within_one_sigma{};  // share, per offset
  int with_sigma_obs = 0;
  double spearman = 0;  // NaN with fewer than 2 or constant values
  double mean_divergence = 0;
};

Calibration CalibrateDetections(const std::vector<GtItem>& gts, const std::vector<Detection>& dets,
                                double match_iou = 0.5);

// |z_g - z_p| / sigma per offset (the error CalibrateDetections compares
// with sigma) of every matched detection that reports offsets, Q and sigma,
// in MatchDetections' order; *det_index (optional) gets each one's index in
// dets.
std::vector<std::array<double, 6>> NormalisedOffsetErrors(const std::vector<GtItem>& gts,
                                                          const std::vector<Detection>& dets,
                                                          double match_iou = 0.5,
                                                          std::vector<int>* det_index = nullptr);

// Per offset, the smallest factor s such that a share of at least coverage
// (in (0, 1)) of the normalised errors is <= s: scaling every sigma by s
// puts that share within one sigma. 1 for an offset with no errors.
std::array<double, 6> CoverageScales(const std::vector<std::array<double, 6>>& errors,
                                     double coverage);

// Post-hoc recalibration of a detector's sigmas (ellipse-cnn's
// `calibrate-detector`, detector/cnn/cnn_train.h): the detections of each
// (dataset, detections) pair matched to its GTs by category as `score` does,
// pooled per category over the pairs, and CoverageScales of each category.
// {"coverage": c, "match_iou": 0.5, "sigma_scale": {category: [6]},
//  "matched": {category: n}}; a category with no matched detection is left
// out (its sigmas stay as predicted).
Json FitSigmaScales(
    const std::vector<std::pair<std::filesystem::path, std::vector<Detection>>>& sets,
    double coverage);

// FitSigmaScales' factors as calibrate-detector reports them, a line per
// category: "  CATEGORY   (N matched): f1 ... f6" (3 decimals).
std::string FormatSigmaScales(const Json& fit);

double SpearmanCorrelation(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace occ
