// detect, train-detector and score: argument parsing and dispatch to
// detector/ and bench/ (score --estimates goes to RunScoreEstimates).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "apps/occbench/verbs.h"
#include "bench/result_file.h"
#include "bench/score2d.h"
#include "bench/score2d_report.h"
#include "dataset/detections_file.h"
#include "dataset/estimates_file.h"
#include "dataset/manifest.h"
#include "dataset/models.h"
#include "detector/cnn/cnn_detect.h"
#include "detector/cnn/cnn_train.h"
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
  std::string method = "ellipse-unc";
  std::vector<std::string> data;
  std::string out, val, resume;
  int threads = 0;
  int iterations = 6000, batch = 12, crop = 192;
  int input_long = 256, width = 32, head = 64;
  double lr = 2e-3;
  unsigned long long seed = 1;
};

struct ScoreArgs {
  std::string data, detections, estimates, by, out;
  double bin_width = 0.1;
};

int RunDetectCnn(const DetectArgs& a) {
  cnn::CnnDetectOptions o;
  o.model = a.model;
  o.threads = a.threads;
  cnn::CnnDetectSummary s;
  const DetectionsFile f = cnn::RunCnnDetector(a.data, o, &s);
  WriteDetections(a.out, f);
  std::printf("wrote %s: %d detections in %d images, %.2f s (%.1f images/s)\n",
              a.out.c_str(), s.detections, s.images, s.seconds,
              s.seconds > 0 ? s.images / s.seconds : 0.0);
  return 0;
}

int RunDetect(const DetectArgs& a) {
  if (a.method == "ellipse-cnn") {
    if (!a.masks.empty()) {
      throw BadInput("", "--masks", "ellipse-cnn reads the RGB images only");
    }
    return RunDetectCnn(a);
  }
  DetectOptions o;
  o.method = ParseMethod(a.method);
  o.masks = a.masks;
  o.model = a.model;
  o.noise = a.noise;
  o.seed = a.seed;
  o.threads = a.threads;
  if (!a.model.empty() && o.method != Method::kEllipseUnc) {
    throw BadInput("", "--model", "only ellipse-unc and ellipse-cnn take a model");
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

// Validation AP of ellipse-cnn during training: 2D scoring from bench/ at
// ellipse IoU 0.5 and the paper's thresholds.
Json ValidationMetrics(const std::filesystem::path& dir,
                       const std::vector<Detection>& dets) {
  const std::map<int, SceneAnnotations> scenes = ReadAllScenes(dir);
  const ModelCategories categories = ReadModelCategories(dir);
  Score2dOptions half;
  half.iou_thresholds = {0.5};
  const Score2d s50 = ScoreDetections(dets, scenes, half, &categories);
  const Score2d s = ScoreDetections(dets, scenes, {}, &categories);
  return {{"AP50", s50.overall.AP_star}, {"AP_star", s.overall.AP_star}};
}

int RunTrainCnn(const TrainArgs& a, const std::string& command) {
  cnn::CnnTrainOptions o;
  for (const std::string& d : a.data) o.data.push_back(d);
  o.out = a.out;
  o.val = a.val;
  o.resume = a.resume;
  o.iterations = a.iterations;
  o.batch = a.batch;
  o.crop = a.crop;
  o.input_long = a.input_long;
  o.width = a.width;
  o.head = a.head;
  o.lr = a.lr;
  o.threads = a.threads;
  o.seed = a.seed;
  o.progress = isatty(2) != 0;
  o.command = command;
  o.validate = ValidationMetrics;
  const cnn::CnnTrainSummary s = cnn::TrainCnn(o);
  std::printf("wrote %s: %d iterations (from %d) in %.1f s\n", a.out.c_str(),
              s.iterations, s.start_iteration, s.seconds);
  return 0;
}

int RunTrain(const TrainArgs& a, const std::string& command) {
  if (a.method == "ellipse-cnn") return RunTrainCnn(a, command);
  if (a.method != "ellipse-unc") {
    throw BadInput("", "--method",
                   "expected ellipse-unc or ellipse-cnn, got '" + ShortValue(a.method) + "'");
  }
  if (!a.val.empty() || !a.resume.empty()) {
    throw BadInput("", a.val.empty() ? "--resume" : "--val",
                   "only ellipse-cnn trains in iterations (ellipse-unc is a "
                   "closed fit)");
  }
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
      throw BadInput("", "--by",
                     "expected 'visibility', got '" + ShortValue(a.by) + "'");
    }
    if (!(a.bin_width > 0 && a.bin_width <= 1)) {
      throw BadInput("", "--bin-width", "expected a width in (0, 1]");
    }
    // Scoring is linear in the number of bins (1 / width, rounded up).
    if (std::ceil(1 / a.bin_width - 1e-9) > kMaxVisibilityBins) {
      char least[32];
      std::snprintf(least, sizeof least, "%g", 1.0 / kMaxVisibilityBins);
      throw BadInput("", "--bin-width",
                     "expected a width giving at most " +
                         std::to_string(kMaxVisibilityBins) +
                         " visibility bins (a width of at least " + least +
                         "; README, Input limits)");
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
                  "bbox, maskfit, ellipse-unc, oracle-noise, ellipse-cnn")
      ->required();
  det->add_option("--out", d.out, "Detections file")->required();
  det->add_option("--model", d.model,
                  "Detector model JSON (ellipse-unc; default: bundled)");
  det->add_option("--masks", d.masks,
                  "Instance masks from an outside folder "
                  "(MASKS/SPLIT/SSSSSS/mask_visib/IIIIII_GGGGGG.png)");
  det->add_option("--noise", d.noise,
                  "oracle-noise: noise scale (0: exact GT)");
  det->add_option("--seed", d.seed, "oracle-noise: 64-bit seed")
      ->check(SeedValidator());
  det->add_option("--threads", d.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  verbs[det] = [] { return RunDetect(d); };

  static TrainArgs t;
  CLI::App* train = app.add_subcommand(
      "train-detector",
      "Train a detector's model: ellipse-unc (KL losses, paper eq. 6 and 8, "
      "JSON) or ellipse-cnn (the CNN on RGB images, torch archive)");
  train->add_option("--method", t.method, "ellipse-unc (default) or ellipse-cnn");
  train->add_option("--data", t.data, "Training dataset folder (repeatable)")
      ->required();
  train->add_option("--out", t.out, "Model file")->required();
  train->add_option("--val", t.val, "ellipse-cnn: validation dataset (AP per epoch)");
  train->add_option("--resume", t.resume, "ellipse-cnn: checkpoint to resume (OUT.checkpoint)");
  train->add_option("--iterations", t.iterations, "ellipse-cnn: iterations (default 6000)");
  train->add_option("--batch", t.batch, "ellipse-cnn: images per iteration (default 12)");
  train->add_option("--crop", t.crop, "ellipse-cnn: training crop side (default 192)");
  train->add_option("--input-long", t.input_long,
                    "ellipse-cnn: the image's longer side at the input (default 256)");
  train->add_option("--width", t.width, "ellipse-cnn: first-stage channels (default 32)");
  train->add_option("--head", t.head, "ellipse-cnn: decoder/head channels (default 64)");
  train->add_option("--lr", t.lr, "ellipse-cnn: Adam learning rate (default 2e-3)");
  train->add_option("--seed", t.seed, "ellipse-cnn: 64-bit seed (default 1)")
      ->check(SeedValidator());
  train->add_option("--threads", t.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  verbs[train] = [] {
    std::vector<std::string> argv = {"occbench", "train-detector"};
    if (t.method != "ellipse-unc") argv.insert(argv.end(), {"--method", t.method});
    for (const std::string& x : t.data) argv.insert(argv.end(), {"--data", x});
    argv.insert(argv.end(), {"--out", t.out});
    if (t.method == "ellipse-cnn") {
      if (!t.val.empty()) argv.insert(argv.end(), {"--val", t.val});
      for (const auto& [flag, v] :
           std::vector<std::pair<std::string, long long>>{
               {"--iterations", t.iterations}, {"--batch", t.batch},
               {"--crop", t.crop}, {"--input-long", t.input_long},
               {"--width", t.width}, {"--head", t.head},
               {"--threads", t.threads}}) {
        argv.insert(argv.end(), {flag, std::to_string(v)});
      }
      char lr[32];
      std::snprintf(lr, sizeof lr, "%.6g", t.lr);
      argv.insert(argv.end(), {"--lr", lr, "--seed", std::to_string(t.seed)});
    }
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
