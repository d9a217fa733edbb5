// `score --estimates` end to end: read and check an estimates file against a
// dataset, score it (score3d.h) and present it as an occbench-result/1 file
// (task "estimation3d") and as a line for the terminal; and the paper's
// Tables I and II (average O3D; axis-angle and position errors) of many
// such scores, as `estimate-sweep` prints them.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "bench/result_file.h"
#include "bench/score3d.h"
#include "dataset/json_util.h"

namespace occ {

struct EstimationScoreRun {
  std::string method, dataset;
  Json estimation;  // the estimates file's params
  Score3d score;
};

// BadInput (exit 2) for an estimates file that is malformed or made for
// another dataset, naming the file, the entry and the field. Scenes that
// dataset.json marks as not static are noted on stderr.
EstimationScoreRun ScoreEstimatesFile(const std::filesystem::path& data,
                                      const std::filesystem::path& estimates);

ResultFile EstimationResult(const EstimationScoreRun& run, const std::string& estimates_path,
                            const std::string& command);

// "METHOD: O3D ..., angle ... deg, position ... mm over N estimable
// instances (F failed)\n".
std::string FormatEstimationLine(const EstimationScoreRun& run);

// Tables I and II of the paper: rows the methods, columns dataset x view
// setting (and, in Table II, x metric), one decimal; "-" where no instance
// was estimable (O3D) or estimated (errors). Datasets appear in the order of
// their index (one folder may be given twice), settings and methods in the
// order they are first added.
class Tables3d {
 public:
  // Scores one cell of dataset `index`, named `dataset`; returns the line
  // that reports it as the sweep runs,
  // "DATASET METHOD views SETTING: O3D ... in S s\n".
  std::string Add(size_t index, const std::string& dataset, const std::string& setting,
                  const std::string& method, const Score3d& score, double seconds);
  // Both tables, then the estimable and failed counts per setting.
  std::string Format() const;

 private:
  struct Cell {
    double O3D = 0, angle = 0, pos = 0;
    int estimable = 0, estimated = 0, failed = 0;
  };
  std::vector<std::string> datasets_, settings_, methods_;
  std::map<std::tuple<size_t, size_t, size_t>, Cell> cells_;
  const Cell& At(size_t dataset, size_t setting, size_t method) const;
};

}  // namespace occ
