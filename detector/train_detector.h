// `train-detector --method ellipse-unc`: the uncertainty model of ellipse-unc
// (unc_model.h: KL losses, paper eq. 6 and 8) trained on the visible masks of
// one or more datasets (CollectTrainingSamples, detect.h), each dataset
// weighing the same in the loss however many instances it has, and written
// as a model file. (ellipse-cnn trains in detector/cnn/cnn_train.h.)
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace occ {

struct TrainDetectorOptions {
  std::vector<std::filesystem::path> data;  // training datasets
  std::filesystem::path out;                // the model file
  int threads = 0;                          // 0: all cores
  std::string command;                      // recorded in the model's "training"
};

struct TrainDetectorSummary {
  size_t instances = 0;  // training samples, all datasets
  // In-sample calibration, for a first look: per offset (dx, dy, da, db,
  // dtheta, ds), the share of samples whose error is within one predicted
  // sigma.
  std::array<double, 6> within_one_sigma{};
};

// BadInput for an unreadable dataset; the model is written whole or not at
// all.
TrainDetectorSummary TrainUncDetector(const TrainDetectorOptions& options);

}  // namespace occ
