// Running a bundled detector over a dataset, and collecting ellipse-unc's
// training set. Images run in parallel (TBB); results are gathered in
// (scene, image, GT index) order, so the output bytes never depend on the
// thread count.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dataset/detections_file.h"
#include "detector/methods.h"
#include "detector/unc_model.h"

namespace occ {

struct DetectOptions {
  Method method = Method::kMaskfit;
  std::filesystem::path masks;  // outside masks (empty: mask_visib/)
  std::filesystem::path model;  // ellipse-unc (empty: the bundled default)
  double noise = 1;             // oracle-noise scale (>= 0)
  uint64_t seed = 0;            // oracle-noise
  int threads = 0;              // 0: all cores
};

struct DetectSummary {
  int images = 0;
  int instances = 0;  // masks seen (or GTs, for the oracle)
  int detections = 0;
  double seconds = 0;  // detection proper, after the annotations are read
};

// The detections file for dataset `dir` (its hash and the method's params
// filled in). BadInput for bad options, an unreadable dataset or masks.
DetectionsFile RunDetector(const std::filesystem::path& dir, const DetectOptions& options,
                           DetectSummary* summary = nullptr);

// Every visible mask of the dataset with a GT ellipse: the fit, its
// features and offsets, and the GT offsets on the same Q.
std::vector<TrainingSample> CollectTrainingSamples(const std::filesystem::path& dir,
                                                   int threads = 0);

}  // namespace occ
