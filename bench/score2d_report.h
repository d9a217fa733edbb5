// `score --detections` end to end: read and check a detections file against
// a dataset, score it (score2d.h), calibrate its uncertainties when it has
// any (calibration.h), and present it as an occbench-result/1 file
// (task "detection2d") and as a table for the terminal.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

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
ResultFile DetectionResult(const DetectionScoreRun& run,
                           const std::string& detections_path,
                           const std::string& command);

// Overall metrics, then one line per visibility bin, then calibration.
std::string FormatDetectionTable(const DetectionScoreRun& run);

}  // namespace occ
