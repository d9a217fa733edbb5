// Calibration of predicted uncertainties (issue 4): detections matched to GTs
// (MatchDetections at IoU >= 0.5, nothing ignored) that report offsets on Q
// and sigmas. Per offset, the share of detections whose error |z_g - z_p|
// (the GT's offsets on the detection's Q, dtheta rectified by eq. 3) is at
// most the predicted sigma; and Spearman's rank correlation (average ranks
// for ties) between sigma_obs and the actual divergence (eq. 4 then eq. 8 on
// the detection's Q).
#pragma once

#include <array>
#include <vector>

#include "bench/score2d.h"

namespace occ {

struct Calibration {
  double match_iou = 0.5;
  int matched = 0;     // matched detections
  int with_sigma = 0;  // ... reporting offsets, Q and sigma
  std::array<double, 6> within_one_sigma{};  // share, per offset
  int with_sigma_obs = 0;
  double spearman = 0;  // NaN with fewer than 2 or constant values
  double mean_divergence = 0;
};

Calibration CalibrateDetections(const std::vector<GtItem>& gts,
                                const std::vector<Detection>& dets,
                                double match_iou = 0.5);

double SpearmanCorrelation(const std::vector<double>& x,
                           const std::vector<double>& y);

}  // namespace occ
