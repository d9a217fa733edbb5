// `score --detections` end to end: read and check a detections file against
// a dataset, score it (score2d.h), calibrate its uncertainties when it has
// any (calibration.h), and present it as an occbench-result/1 file
// (task "detection2d") and as a table for the terminal.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bench/calibration.h"
#include "bench/result_file.h"
#include "bench/score2d.h"

namespace occ {

struct DetectionScoreRun {
  std::string method, dataset;
  bool by_category = false;  // the detections carry categories
  Score2dOptions options;
  Score2d score;
  std::optional<Calibration> calibration;  // when a detection has sigmas
};

// BadInput (exit 2) for a detections file that is malformed or made for
// another dataset, naming the file, the entry and the field. A file whose
// detections carry categories is scored over the categories of the
// dataset's models_info.json (score2d.h).
DetectionScoreRun ScoreDetectionsFile(const std::filesystem::path& data,
                                      const std::filesystem::path& detections,
                                      const Score2dOptions& options);

// NaN metrics become null.
ResultFile DetectionResult(const DetectionScoreRun& run, const std::string& detections_path,
                           const std::string& command);

// Overall metrics, then one line per visibility bin, then calibration.
std::string FormatDetectionTable(const DetectionScoreRun& run);

// Validation of a detector in training (ellipse-cnn's per-epoch check,
// detector/cnn/cnn_train.h): {"AP50": AP* at ellipse IoU 0.5 alone,
// "AP_star": AP* at the paper's thresholds} of `detections` on dataset
// `dir`, over its models' categories.
Json DetectionValidationMetrics(const std::filesystem::path& dir,
                                const std::vector<Detection>& detections);

}  // namespace occ
