// Training ellipse-cnn (occbench train-detector --method ellipse-cnn).
//
// Data: the training datasets' images at the network's base scale, each
// dataset drawn with the same probability (so a small set weighs as much as
// a large one), an image uniformly within it. Each sample is augmented as
// in the paper (flip, scale, shift, rotation; cnn_data.h transforms the
// labels exactly) plus a brightness/contrast jitter, and cropped to
// crop x crop pixels.
//
// Loss per batch: CenterNet's focal loss on the category heatmaps, L1 on
// the visible box's log size and the centre's sub-cell offset, and at each
// object centre the paper's eq. 7 KL loss of the six offsets with their
// predicted alpha = log sigma^2 plus eq. 9's loss on alpha_d with the
// normalised-ellipse divergence of eq. 4 and 8 (its gradient reaches the
// offsets too: the KL loss of the whole predicted ellipse). Adam, a linear
// warm-up then a cosine decay of the learning rate.
//
// Reproducible: every sample's image and augmentation are a pure function
// of (seed, iteration, slot), the weights' initialisation of the seed. A
// checkpoint (OUT.checkpoint, written atomically at the end of every epoch:
// a pass over the images, at least 25 iterations) holds the weights, their
// moving average, Adam's state and the iteration; a run resumed from it with
// the same options and thread count ends with the same weights as one that
// ran through. The model written (and validated) is the moving average
// of the weights (options.ema), not the last iterate, and it has no heatmap
// channel for a category that no training set annotates (an occluder model's
// category in models_info.json): nothing taught it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dataset/detections_file.h"
#include "dataset/json_util.h"

namespace occ::cnn {

inline constexpr char kCnnCheckpointFormat[] = "occbench-ellipse-cnn-checkpoint/1";

struct CnnTrainOptions {
  std::vector<std::filesystem::path> data;
  std::filesystem::path out;     // the model file
  std::filesystem::path val;     // optional validation dataset
  std::filesystem::path resume;  // optional checkpoint
  int iterations = 6000;
  int batch = 12;
  int crop = 192;
  int input_long = 256, width = 32, head = 64;
  double lr = 2e-3;
  // Decay of the exponential moving average of the weights (and of the batch
  // norms' statistics) that validation reads and the model file keeps; 0
  // keeps the last iterate. The decay ramps up as min(ema, (1 + i) / (10 + i))
  // so that a short run is not dominated by its random start.
  double ema = 0.999;
  // --offset-box predicted: the offsets' targets (and the divergence that
  // sigma_obs learns) are taken on the predicted box's Q, as the detector
  // applies them, where that box overlaps the GT box by IoU >= 0.5 (on the
  // GT box's Q elsewhere); gt: always on the GT box's Q.
  bool offsets_on_predicted_box = false;
  int threads = 0;
  uint64_t seed = 1;
  bool progress = false;  // a progress bar on stderr (a terminal)
  std::string command;    // recorded in the model
  // Validation metrics of the val set's detections (JSON object of numbers,
  // printed per epoch), given by the caller (scoring lives in bench/).
  std::function<Json(const std::filesystem::path& dir, const std::vector<Detection>& detections)>
      validate;
};

struct CnnTrainSummary {
  int iterations = 0, epochs = 0, start_iteration = 0;
  double seconds = 0;
  Json history = Json::array();  // per epoch: iteration, losses, val
};

// Trains and writes options.out (and OUT.checkpoint). BadInput for bad
// options, unreadable datasets and a checkpoint of other options.
CnnTrainSummary TrainCnn(const CnnTrainOptions& options);

std::filesystem::path CheckpointPath(const std::filesystem::path& out);

}  // namespace occ::cnn
