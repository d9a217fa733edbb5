// Inside the leaderboard: results grouped into tables (one per task and
// dataset hash) and the rows' values, shared by the Markdown, CSV and HTML
// writers.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bench/leaderboard.h"

namespace occ::lb {

struct Row {
  const LeaderboardEntry* entry = nullptr;
  std::string method;
  std::string detector;  // estimation3d: the detections' method, when known
  bool failed = false;
  std::string error;
  bool task_is_3d = false;
  // estimation3d: the view setting
  std::string views_label;  // "1", "1/2", "K=8", "all"
  double view_ratio = 0;    // > 0 for ratio settings (1: all views)
  int view_count = 0;       // > 0 for K settings
  double seconds = 0;       // sum of the timing fields
  int command_index = 0;    // into Model::commands
};

struct Table {
  std::string task;  // detection2d, estimation3d
  std::string dataset_hash;
  std::string title;          // dataset name(s) and a short hash
  std::string dataset_group;  // sweep dataset group, when one
  std::optional<std::pair<double, double>> visibility_bin;
  std::vector<Row> rows;
};

struct Model {
  std::vector<Table> tables;          // detection2d first, then estimation3d
  std::vector<std::string> commands;  // reproduce commands, each once
  std::string results_href;           // link prefix to the result files
};

Model BuildModel(const std::vector<LeaderboardEntry>& entries, const std::string& results_href);

// Metric value or NaN when absent or null.
double Metric(const Row& r, const char* key);

// "12.3" (one decimal as the paper's tables) or "-" for NaN.
std::string Fmt(double v);

std::string RenderHtml(const Model& m);

}  // namespace occ::lb
