// Verb registration for the occbench executable: argument parsing and
// dispatch only. Each Add*Verbs registers CLI11 subcommands and, for each,
// the function that runs it (returning the exit status).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <string>

namespace occ::app {

using VerbTable = std::map<const CLI::App*, std::function<int()>>;

void AddGeometryVerbs(CLI::App& app, VerbTable& verbs);  // mvee, perf
void AddGenerateVerbs(CLI::App& app, VerbTable& verbs);  // generate
void AddSweepVerbs(CLI::App& app, VerbTable& verbs);     // sweep, leaderboard, demo
void AddShowVerbs(CLI::App& app, VerbTable& verbs);      // show, verify
void AddMergeVerbs(CLI::App& app, VerbTable& verbs);     // merge
void AddDetectVerbs(CLI::App& app, VerbTable& verbs);    // detect, train-detector, score
void AddEstimateVerbs(CLI::App& app, VerbTable& verbs);  // estimate, estimate-sweep

// score --estimates: O3D, axis-angle and position errors (SPEC section 6)
// into an occbench-result/1 file; `command` is recorded in it.
int RunScoreEstimates(const std::string& data, const std::string& estimates,
                      const std::string& out, const std::string& command);

}  // namespace occ::app
