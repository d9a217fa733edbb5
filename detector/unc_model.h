// ellipse-unc's learned part: from features of the geometric fit to an
// offset correction and log-variances (paper section III).
//
// For a fit with offsets d_fit on the visible square Q (eq. 1) and feature
// vector f (standardised by the training set's mean and scale, f[0] = 1):
//   offsets  d_j   = d_fit_j + w_j . f        (dtheta wrapped to (-1/2, 1/2])
//   sigma_j        = exp(alpha_j / 2),  alpha_j = v_j . f   (eq. 5)
//   sigma_obs      = exp(alpha_d / 2),  alpha_d = u . f
// Training minimises the weighted mean KL losses plus a small ridge: eq. 6
// (smooth L1 form) per offset, the error z_g - z_p rectified by eq. 3 for
// dtheta, over (w_j, v_j) jointly; then eq. 8 over u, with the divergence (eq.
// 4 then the Gaussian KL) of the corrected ellipse to the GT, smooth L1 as in
// eq. 6 (so for divergences below 1, sigma_obs^2 estimates the mean squared
// divergence). L-BFGS from a fixed start: deterministic.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "dataset/json_util.h"
#include "detector/ellipse_fit.h"
#include "detector/silhouette.h"
#include "geometry/offsets.h"

namespace occ {

inline constexpr int kNumFeatures = 14;
using Features = std::array<double, kNumFeatures>;
extern const char* const kFeatureNames[kNumFeatures];

// Raw features (f[0] = 1): shares of free, occluded and border edges, fit
// RMS / Ql, angular coverage, log area ratios (mask : fit, mask : MVEE,
// fit : MVEE), the fit's s and log(b/a), its size in mm from the median depth
// (log(El z / fx / 100 mm), 0 without depth), log(Ql / 100 px), fitted.
Features ComputeFeatures(const Silhouette& s, const EllipseFit& fit, const Square& q, double fx);

// Eq. 6 (smooth L1 form): value and derivatives in e = z_g - z_p and alpha.
struct KlTerm {
  double value, d_e, d_alpha;
};
KlTerm OffsetKlLoss(double e, double alpha);
// Eq. 8: value and derivative in alpha_d for a divergence d >= 0.
KlTerm ObservationKlLoss(double d, double alpha_d);

struct UncModel {
  Features mean{}, scale{};  // standardisation; mean[0] = 0, scale[0] = 1
  std::array<Features, 6> correction{}, log_var{};
  Features log_var_obs{};
  Json training = Json::object();  // what it was trained on, and how
};

struct UncPrediction {
  Offsets offsets{};
  std::array<double, 6> sigma{};
  double sigma_obs = 0;
};

UncPrediction PredictUnc(const UncModel& m, const Features& f, const Offsets& fit);

struct TrainingSample {
  double weight = 1;  // in the mean loss (train-detector balances datasets)
  Features features{};
  Offsets fit{}, gt{};  // on the same Q
  Ellipse gt_ellipse;
  Square q;
};

struct TrainOptions {
  double ridge = 1e-3;
  int max_iterations = 3000;
};

// kBadInput (field "samples") for fewer than 2 * kNumFeatures samples.
UncModel TrainUncModel(const std::vector<TrainingSample>& samples,
                       const TrainOptions& options = {});

// The error z_g - z_p of each offset (dtheta rectified, eq. 3).
std::array<double, 6> OffsetErrors(const Offsets& gt, const Offsets& pred);

// "occbench-detector-model/1" JSON; reading is strict (BadInput naming file
// and field; a model with other feature names is refused).
std::string EncodeModel(const UncModel& m);
UncModel DecodeModel(const std::string& text, const std::string& file);
UncModel ReadModel(const std::filesystem::path& path);
void WriteModel(const std::filesystem::path& path, const UncModel& m);

}  // namespace occ
