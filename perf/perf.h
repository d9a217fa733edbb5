// The perf harness behind `occbench perf`: one figure per line,
// "name: value unit". Comparisons are made side by side in one run (ratios),
// since the machines are shared and noisy.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace occ {

struct PerfOptions {
  std::string models_dir;  // assimp-testmodels folder
  std::string filter;      // run only cases whose name contains this
  int repeats = 7;         // timed runs per case (the median is reported)
};

// One figure: "name: value unit".
using PerfFigure = std::function<void(const std::string& name, double value, const char* unit)>;

// Prints every figure to out; returns the number of cases run.
int RunPerf(const PerfOptions& options, std::ostream& out);

}  // namespace occ
