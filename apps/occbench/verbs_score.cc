// score (SPEC section 4): argument parsing and dispatch to bench/:
// detections to score2d_report.h, estimates to score3d_report.h.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "apps/occbench/verbs.h"
#include "bench/result_file.h"
#include "bench/score2d_report.h"
#include "bench/score3d_report.h"
#include "util/error.h"

namespace occ::app {
namespace {

struct ScoreArgs {
  std::string data, detections, estimates, by, out;
  double bin_width = 0.1;
};

int RunScoreEstimates(const ScoreArgs& a, const std::string& command) {
  const EstimationScoreRun run = ScoreEstimatesFile(a.data, a.estimates);
  WriteResult(a.out, EstimationResult(run, a.estimates, command));
  std::fputs(FormatEstimationLine(run).c_str(), stdout);
  return 0;
}

int RunScore(const ScoreArgs& a, const std::string& command) {
  if (a.detections.empty() == a.estimates.empty()) {
    throw BadInput("", "--detections/--estimates",
                   "give exactly one of --detections FILE or --estimates FILE");
  }
  if (!a.estimates.empty()) {
    return RunScoreEstimates(a, command);
  }
  Score2dOptions o;
  if (!a.by.empty()) {
    if (a.by != "visibility") {
      throw BadInput("", "--by", "expected 'visibility', got '" + ShortValue(a.by) + "'");
    }
    const std::string problem = VisibilityBinWidthProblem(a.bin_width);
    if (!problem.empty()) throw BadInput("", "--bin-width", problem);
    o.bin_width = a.bin_width;
  }
  const DetectionScoreRun run = ScoreDetectionsFile(a.data, a.detections, o);
  WriteResult(a.out, DetectionResult(run, a.detections, command));
  std::cout << FormatDetectionTable(run) << "wrote " << a.out << "\n";
  return 0;
}

}  // namespace

void AddScoreVerbs(CLI::App& app, VerbTable& verbs) {
  static ScoreArgs s;
  CLI::App* score = app.add_subcommand("score", "Score detections or estimates");
  score->add_option("--data", s.data, "Dataset folder")->required();
  score->add_option("--detections", s.detections, "Detections file");
  score->add_option("--estimates", s.estimates, "Estimates file");
  score->add_option("--by", s.by, "Breakdown (visibility)");
  score->add_option("--bin-width", s.bin_width, "Visibility bin width (default 0.1)");
  score->add_option("--out", s.out, "Result file")->required();
  verbs[score] = [] {
    std::vector<std::string> argv = {"occbench", "score", "--data", s.data};
    if (!s.detections.empty()) argv.insert(argv.end(), {"--detections", s.detections});
    if (!s.estimates.empty()) argv.insert(argv.end(), {"--estimates", s.estimates});
    if (!s.by.empty()) {
      char w[32];
      std::snprintf(w, sizeof w, "%.15g", s.bin_width);
      argv.insert(argv.end(), {"--by", s.by, "--bin-width", w});
    }
    argv.insert(argv.end(), {"--out", s.out});
    return RunScore(s, ShellCommand(argv));
  };
}

}  // namespace occ::app
