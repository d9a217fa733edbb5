// detect, train-detector and score: argument parsing and dispatch to
// detector/ and bench/ (score --estimates goes to RunScoreEstimates).
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "apps/occbench/verbs.h"
#include "bench/result_file.h"
#include "bench/score2d_report.h"
#include "dataset/detections_file.h"
#include "dataset/manifest.h"
#include "detector/detect.h"
#include "geometry/error.h"

namespace occ::app {
namespace {

struct DetectArgs {
  std::string data, method, out, model, masks;
  double noise = 1;
  unsigned long long seed = 0;
  int threads = 0;
};

struct TrainArgs {
  std::vector<std::string> data;
  std::string out;
  int threads = 0;
};

struct ScoreArgs {
  std::string data, detections, estimates, by, out;
  double bin_width = 0.1;
};

int RunDetect(const DetectArgs& a) {
  DetectOptions o;
  o.method = ParseMethod(a.method);
  o.masks = a.masks;
  o.model = a.model;
  o.noise = a.noise;
  o.seed = a.seed;
  o.threads = a.threads;
  if (!a.model.empty() && o.method != Method::kEllipseUnc) {
    throw BadInput("", "--model", "only ellipse-unc takes a model");
  }
  DetectSummary s;
  const DetectionsFile f = RunDetector(a.data, o, &s);
  WriteDetections(a.out, f);
  std::printf(
      "wrote %s: %d detections of %d instances in %d images, %.2f s "
      "(%.0f instances/s)\n",
      a.out.c_str(), s.detections, s.instances, s.images, s.seconds,
      s.seconds > 0 ? s.instances / s.seconds : 0.0);
  return 0;
}

int RunTrain(const TrainArgs& a, const std::string& command) {
  std::vector<std::vector<TrainingSample>> sets;
  Json datasets = Json::array();
  size_t total = 0;
  for (const std::string& d : a.data) {
    sets.push_back(CollectTrainingSamples(d, a.threads));
    const std::vector<TrainingSample>& s = sets.back();
    total += s.size();
    datasets.push_back(
        {{"path", d}, {"dataset", DatasetHash(d)}, {"instances", s.size()}});
  }
  // Each dataset weighs the same in the loss, however many instances it has.
  std::vector<TrainingSample> samples;
  for (std::vector<TrainingSample>& s : sets) {
    for (TrainingSample& t : s) {
      t.weight = double(total) / (sets.size() * s.size());
      samples.push_back(t);
    }
  }
  UncModel m = TrainUncModel(samples);
  m.training["balance"] = "each dataset weighs the same";
  m.training["datasets"] = datasets;
  m.training["command"] = command;
  WriteModel(a.out, m);
  // In-sample calibration, for a first look.
  std::array<int, 6> inside{};
  for (const TrainingSample& t : samples) {
    const UncPrediction p = PredictUnc(m, t.features, t.fit);
    const auto e = OffsetErrors(t.gt, p.offsets);
    for (int j = 0; j < 6; ++j) inside[j] += std::abs(e[j]) <= p.sigma[j];
  }
  std::printf(
      "wrote %s: trained on %zu instances; in-sample share within 1 "
      "sigma:",
      a.out.c_str(), samples.size());
  for (int j = 0; j < 6; ++j)
    std::printf(" %.3f", double(inside[j]) / samples.size());
  std::printf("\n");
  return 0;
}

int RunScore(const ScoreArgs& a, const std::string& command) {
  if (a.detections.empty() == a.estimates.empty()) {
    throw BadInput("", "--detections/--estimates",
                   "give exactly one of --detections FILE or --estimates FILE");
  }
  if (!a.estimates.empty()) {
    return RunScoreEstimates(a.data, a.estimates, a.out, command);
  }
  Score2dOptions o;
  if (!a.by.empty()) {
    if (a.by != "visibility") {
      throw BadInput("", "--by", "expected 'visibility', got '" + a.by + "'");
    }
    if (!(a.bin_width > 0 && a.bin_width <= 1)) {
      throw BadInput("", "--bin-width", "expected a width in (0, 1]");
    }
    o.bin_width = a.bin_width;
  }
  const DetectionScoreRun run = ScoreDetectionsFile(a.data, a.detections, o);
  WriteResult(a.out, DetectionResult(run, a.detections, command));
  std::cout << FormatDetectionTable(run) << "wrote " << a.out << "\n";
  return 0;
}

std::string Quoted(std::vector<std::string> argv) { return ShellCommand(argv); }

}  // namespace

void AddDetectVerbs(CLI::App& app, VerbTable& verbs) {
  static DetectArgs d;
  CLI::App* det =
      app.add_subcommand("detect", "Run a bundled detector over a dataset");
  det->add_option("--data", d.data, "Dataset folder")->required();
  det->add_option("--method", d.method,
                  "bbox, maskfit, ellipse-unc, oracle-noise")
      ->required();
  det->add_option("--out", d.out, "Detections file")->required();
  det->add_option("--model", d.model,
                  "Detector model JSON (ellipse-unc; default: bundled)");
  det->add_option("--masks", d.masks,
                  "Instance masks from an outside folder "
                  "(MASKS/SPLIT/SSSSSS/mask_visib/IIIIII_GGGGGG.png)");
  det->add_option("--noise", d.noise,
                  "oracle-noise: noise scale (0: exact GT)");
  det->add_option("--seed", d.seed, "oracle-noise: 64-bit seed");
  det->add_option("--threads", d.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  verbs[det] = [] { return RunDetect(d); };

  static TrainArgs t;
  CLI::App* train = app.add_subcommand(
      "train-detector",
      "Fit the ellipse-unc model (KL losses, paper eq. 6 and 8)");
  train->add_option("--data", t.data, "Training dataset folder (repeatable)")
      ->required();
  train->add_option("--out", t.out, "Model JSON")->required();
  train->add_option("--threads", t.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  verbs[train] = [] {
    std::vector<std::string> argv = {"occbench", "train-detector"};
    for (const std::string& x : t.data) argv.insert(argv.end(), {"--data", x});
    argv.insert(argv.end(), {"--out", t.out});
    return RunTrain(t, Quoted(argv));
  };

  static ScoreArgs s;
  CLI::App* score =
      app.add_subcommand("score", "Score detections or estimates");
  score->add_option("--data", s.data, "Dataset folder")->required();
  score->add_option("--detections", s.detections, "Detections file");
  score->add_option("--estimates", s.estimates, "Estimates file");
  score->add_option("--by", s.by, "Breakdown (visibility)");
  score->add_option("--bin-width", s.bin_width,
                    "Visibility bin width (default 0.1)");
  score->add_option("--out", s.out, "Result file")->required();
  verbs[score] = [] {
    std::vector<std::string> argv = {"occbench", "score", "--data", s.data};
    if (!s.detections.empty())
      argv.insert(argv.end(), {"--detections", s.detections});
    if (!s.estimates.empty())
      argv.insert(argv.end(), {"--estimates", s.estimates});
    if (!s.by.empty()) {
      char w[32];
      std::snprintf(w, sizeof w, "%.15g", s.bin_width);
      argv.insert(argv.end(), {"--by", s.by, "--bin-width", w});
    }
    argv.insert(argv.end(), {"--out", s.out});
    return RunScore(s, Quoted(argv));
  };
}

}  // namespace occ::app
