// oracle-noise: the GT ellipses with seeded noise, for testing estimators
// apart from detection. Reads the GT (scene_gt_info, scene_gt_ellipse), so it
// is no detector: every GT with an ellipse and a visible square Q gets one
// detection, Q from its bbox_visib.
//
// Noise is added to the offsets on Q (paper eq. 1): offset j gets
// N(0, sigma_j), sigma_j = scale * base_j * (1 + 3 (1 - visib_fract)), base =
// [0.01, 0.01, 0.03, 0.03, 0.01, 0.02] for [dx, dy, da, db, dtheta, ds]; so
// at visibility 1 the centre moves by about 1% of Q's side and the angle by
// 1.8 degrees, four times that at visibility 0. The detection reports these
// true sigmas, and as sigma_obs the root mean square of the normalised
// divergence (eq. 4 and 8) over 64 further draws of the same noise. Draws
// come from Rng(DeriveSeed(seed, scene, image, kDetectorNoise, gt_index)):
// independent of threads. scale 0 gives the GT ellipse exactly, sigmas 0.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "dataset/detections_file.h"
#include "dataset/scene_io.h"

namespace occ {

inline constexpr std::array<double, 6> kOracleBaseSigma = {0.01, 0.01, 0.03, 0.03, 0.01, 0.02};

std::array<double, 6> OracleSigma(double scale, double visib_fract);

// The oracle's detections of one image, in GT order.
std::vector<Detection> OracleDetections(const SceneAnnotations& scene, int scene_id, int im_id,
                                        double scale, uint64_t seed);

}  // namespace occ
