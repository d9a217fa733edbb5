// Post-hoc recalibration of ellipse-cnn's offset sigmas (`occbench
// calibrate-detector`): the network is trained with the KL loss of eq. 6,
// whose sigmas come out too small on images it has not seen (within one
// sigma: 0.16 to 0.52 of the errors on the held-out sets, against 0.68 for a
// calibrated Gaussian). A factor per category and offset, fitted on
// validation datasets (never the test sets), scales exp(alpha / 2) so that a
// share `coverage` of the validation errors falls within one sigma; the
// weights are unchanged. The model file keeps how it was fitted (datasets'
// hashes, matches per category, the command).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "dataset/detections_file.h"
#include "dataset/json_util.h"

namespace occ::cnn {

struct CnnCalibrateOptions {
  std::filesystem::path model;              // empty: the bundled default
  std::vector<std::filesystem::path> data;  // validation datasets
  std::filesystem::path out;                // the recalibrated model file
  double coverage = 0.6827;                 // a Gaussian's share within one sigma
  int threads = 0;                          // 0: all cores
  bool flip_test = true;                    // detections as detect makes them (cnn_detect.h)
  std::string command;                      // recorded in the model
  // The fit (bench/calibration.h, FitSigmaScales), given by the caller
  // (scoring lives in bench/): {"sigma_scale": {category: [6]}, ...}.
  std::function<Json(
      const std::vector<std::pair<std::filesystem::path, std::vector<Detection>>>& sets,
      double coverage)>
      fit;
};

struct CnnCalibrateSummary {
  int images = 0, detections = 0;
  Json calibration;  // as written into the model
};

// Detects every validation dataset with the model's own sigmas (any earlier
// recalibration ignored), fits, and writes options.out whole or not at all.
// BadInput for bad options, unreadable datasets or model.
CnnCalibrateSummary CalibrateCnn(const CnnCalibrateOptions& options);

}  // namespace occ::cnn
