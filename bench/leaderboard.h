// `occbench leaderboard` (SPEC section 4): result files into index.html (one
// static file: sortable tables, inline SVG plots, no network),
// leaderboard.md (the paper-style tables) and leaderboard.csv.
//
// Results are grouped by task and dataset hash; results for different
// dataset hashes never share a table. A result a sweep wrote and one an
// outside method's `occbench score` wrote sit side by side when they score
// the same dataset.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "bench/result_file.h"

namespace occ {

struct LeaderboardEntry {
  std::filesystem::path file;  // relative to the results folder
  ResultFile result;
};

// Every *.json under dir holding an occbench-result/1 (others are skipped;
// a file that claims the format but is malformed is BadInput), sorted by
// path.
std::vector<LeaderboardEntry> CollectResults(const std::filesystem::path& dir);

struct LeaderboardTables {
  std::string markdown, csv, html;
};

LeaderboardTables BuildLeaderboard(const std::vector<LeaderboardEntry>& entries,
                                   const std::string& results_href);

// Writes index.html, leaderboard.md and leaderboard.csv into out (each
// atomically); returns the tables.
LeaderboardTables WriteLeaderboard(const std::filesystem::path& results,
                                   const std::filesystem::path& out);

}  // namespace occ
