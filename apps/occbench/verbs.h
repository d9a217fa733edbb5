// Verb registration for the occbench executable: argument parsing and
// dispatch only. Each Add*Verbs registers CLI11 subcommands and, for each,
// the function that runs it (returning the exit status).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <map>

namespace occ::app {

using VerbTable = std::map<const CLI::App*, std::function<int()>>;

void AddGeometryVerbs(CLI::App& app, VerbTable& verbs);  // mvee, perf, demo
void AddGenerateVerbs(CLI::App& app, VerbTable& verbs);  // generate
void AddPlannedVerbs(CLI::App& app, VerbTable& verbs);   // later issues

}  // namespace occ::app
