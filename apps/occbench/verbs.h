// Verb registration for the occbench executable: argument parsing and
// dispatch only. Each Add*Verbs registers CLI11 subcommands and, for each,
// the function that runs it (returning the exit status).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <string>

#include "util/error.h"

namespace occ::app {

// For --seed: decimal digits only, at most 2^64 - 1. CLI11 alone reads "-5"
// into an unsigned option as 2^64 - 5 and takes "+5", "0x10" and values past
// 2^64 - 1; seeds are recorded and compared as plain decimals.
inline CLI::Validator SeedValidator() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const std::string expected =
            "expected a non-negative 64-bit integer in decimal digits, got '" + ShortValue(s) + "'";
        if (s.empty() || s.size() > 20 || s.find_first_not_of("0123456789") != std::string::npos)
          return expected;
        if (s.size() == 20 && s > "18446744073709551615") return expected;
        return "";
      },
      "UINT64");
}

using VerbTable = std::map<const CLI::App*, std::function<int()>>;

void AddGeometryVerbs(CLI::App& app, VerbTable& verbs);  // mvee
void AddPerfVerbs(CLI::App& app, VerbTable& verbs);      // perf
void AddGenerateVerbs(CLI::App& app, VerbTable& verbs);  // generate
void AddDetectVerbs(CLI::App& app, VerbTable& verbs);  // detect, train-detector, calibrate-detector
void AddScoreVerbs(CLI::App& app, VerbTable& verbs);   // score
void AddEstimateVerbs(CLI::App& app, VerbTable& verbs);  // estimate, estimate-sweep
void AddSweepVerbs(CLI::App& app, VerbTable& verbs);     // sweep, leaderboard, demo
void AddShowVerbs(CLI::App& app, VerbTable& verbs);      // show
void AddVerifyVerbs(CLI::App& app, VerbTable& verbs);    // verify
void AddMergeVerbs(CLI::App& app, VerbTable& verbs);     // merge

}  // namespace occ::app
