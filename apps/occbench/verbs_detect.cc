// detect, train-detector and calibrate-detector (SPEC section 4): argument parsing and dispatch
// to detector/ (detect.h, train_detector.h; the learned detector through
// detector/cnn/), ellipse-cnn's validation scores from bench/.
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "apps/occbench/verbs.h"
#include "bench/calibration.h"
#include "bench/result_file.h"
#include "bench/score2d_report.h"
#include "dataset/detections_file.h"
#include "detector/cnn/cnn_calibrate.h"
#include "detector/cnn/cnn_detect.h"
#include "detector/cnn/cnn_train.h"
#include "detector/detect.h"
#include "detector/train_detector.h"
#include "generator/progress.h"
#include "util/error.h"

namespace occ::app {
namespace {

struct DetectArgs {
  std::string data, method, out, model, masks;
  double noise = 1;
  unsigned long long seed = 0;
  int threads = 0;
  bool uncalibrated = false;
  bool no_flip_test = false;
};

struct TrainArgs {
  std::string method = "ellipse-unc";
  std::vector<std::string> data;
  std::string out, val, resume;
  std::string offset_box = "gt";
  int threads = 0;
  // ellipse-cnn's iterations, batch, crop, input_long, width, head, lr and
  // seed, bound to their flags (the defaults are CnnTrainOptions').
  cnn::CnnTrainOptions cnn;
};

struct CalibrateArgs {
  std::string method, model, out;
  std::vector<std::string> data;
  double coverage = 0.6827;
  int threads = 0;
  bool no_flip_test = false;
};

int RunCalibrate(const CalibrateArgs& a, const std::string& command) {
  if (a.method != "ellipse-cnn") {
    throw BadInput("", "--method",
                   "expected ellipse-cnn (the only detector recalibrated "
                   "post hoc), got '" +
                       ShortValue(a.method) + "'");
  }
  cnn::CnnCalibrateOptions o;
  o.model = a.model;
  for (const std::string& d : a.data) o.data.push_back(d);
  o.out = a.out;
  o.coverage = a.coverage;
  o.threads = a.threads;
  o.flip_test = !a.no_flip_test;
  o.command = command;
  o.fit = FitSigmaScales;
  const cnn::CnnCalibrateSummary s = cnn::CalibrateCnn(o);
  std::printf("wrote %s: sigma factors from %d detections in %d images\n%s", a.out.c_str(),
              s.detections, s.images, FormatSigmaScales(s.calibration).c_str());
  return 0;
}

int RunDetectCnn(const DetectArgs& a) {
  cnn::CnnDetectOptions o;
  o.model = a.model;
  o.threads = a.threads;
  o.uncalibrated = a.uncalibrated;
  o.flip_test = !a.no_flip_test;
  cnn::CnnDetectSummary s;
  const DetectionsFile f = cnn::RunCnnDetector(a.data, o, &s);
  WriteDetections(a.out, f);
  std::printf("wrote %s: %d detections in %d images, %.2f s (%.1f images/s)\n", a.out.c_str(),
              s.detections, s.images, s.seconds, s.seconds > 0 ? s.images / s.seconds : 0.0);
  return 0;
}

int RunDetect(const DetectArgs& a) {
  if (a.method == "ellipse-cnn") {
    if (!a.masks.empty()) {
      throw BadInput("", "--masks", "ellipse-cnn reads the RGB images only");
    }
    return RunDetectCnn(a);
  }
  if (a.uncalibrated) {
    throw BadInput("", "--uncalibrated", "only ellipse-cnn's sigmas are recalibrated");
  }
  if (a.no_flip_test) throw BadInput("", "--no-flip-test", "only ellipse-cnn runs a network");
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

int RunTrainCnn(const TrainArgs& a, const std::string& command) {
  cnn::CnnTrainOptions o = a.cnn;
  for (const std::string& d : a.data) o.data.push_back(d);
  o.out = a.out;
  o.val = a.val;
  o.resume = a.resume;
  o.threads = a.threads;
  o.offsets_on_predicted_box = a.offset_box == "predicted";
  o.progress = ProgressWanted();
  o.command = command;
  o.validate = DetectionValidationMetrics;
  const cnn::CnnTrainSummary s = cnn::TrainCnn(o);
  std::printf("wrote %s: %d iterations (from %d) in %.1f s\n", a.out.c_str(), s.iterations,
              s.start_iteration, s.seconds);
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
  TrainDetectorOptions o;
  o.data.assign(a.data.begin(), a.data.end());
  o.out = a.out;
  o.threads = a.threads;
  o.command = command;
  const TrainDetectorSummary s = TrainUncDetector(o);
  std::printf(
      "wrote %s: trained on %zu instances; in-sample share within 1 "
      "sigma:",
      a.out.c_str(), s.instances);
  for (double share : s.within_one_sigma) std::printf(" %.3f", share);
  std::printf("\n");
  return 0;
}

}  // namespace

void AddDetectVerbs(CLI::App& app, VerbTable& verbs) {
  static DetectArgs d;
  CLI::App* det = app.add_subcommand("detect", "Run a bundled detector over a dataset");
  det->add_option("--data", d.data, "Dataset folder")->required();
  det->add_option("--method", d.method, "bbox, maskfit, ellipse-unc, oracle-noise, ellipse-cnn")
      ->required();
  det->add_option("--out", d.out, "Detections file")->required();
  det->add_option("--model", d.model, "Detector model JSON (ellipse-unc; default: bundled)");
  det->add_option("--masks", d.masks,
                  "Instance masks from an outside folder "
                  "(MASKS/SPLIT/SSSSSS/mask_visib/IIIIII_GGGGGG.png)");
  det->add_option("--noise", d.noise, "oracle-noise: noise scale (0: exact GT)");
  det->add_option("--seed", d.seed, "oracle-noise: 64-bit seed")->check(SeedValidator());
  det->add_option("--threads", d.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  det->add_flag("--uncalibrated", d.uncalibrated,
                "ellipse-cnn: the network's own sigmas, without the model's recalibration "
                "factors (calibrate-detector)");
  det->add_flag("--no-flip-test", d.no_flip_test,
                "ellipse-cnn: one network pass per image, without the mirrored image's pass "
                "(CenterNet's flip test, on by default)");
  verbs[det] = [] { return RunDetect(d); };

  static TrainArgs t;
  CLI::App* train =
      app.add_subcommand("train-detector",
                         "Train a detector's model: ellipse-unc (KL losses, paper eq. 6 and 8, "
                         "JSON) or ellipse-cnn (the CNN on RGB images, torch archive)");
  train->add_option("--method", t.method, "ellipse-unc (default) or ellipse-cnn");
  train->add_option("--data", t.data, "Training dataset folder (repeatable)")->required();
  train->add_option("--out", t.out, "Model file")->required();
  train->add_option("--val", t.val, "ellipse-cnn: validation dataset (AP per epoch)");
  train->add_option("--resume", t.resume, "ellipse-cnn: checkpoint to resume (OUT.checkpoint)");
  train->add_option("--iterations", t.cnn.iterations, "ellipse-cnn: iterations (default 6000)");
  train->add_option("--batch", t.cnn.batch, "ellipse-cnn: images per iteration (default 12)");
  train->add_option("--crop", t.cnn.crop, "ellipse-cnn: training crop side (default 192)");
  train->add_option("--input-long", t.cnn.input_long,
                    "ellipse-cnn: the image's longer side at the input (default 256)");
  train->add_option("--width", t.cnn.width, "ellipse-cnn: first-stage channels (default 32)");
  train->add_option("--head", t.cnn.head, "ellipse-cnn: decoder/head channels (default 64)");
  train->add_option("--lr", t.cnn.lr, "ellipse-cnn: Adam learning rate (default 2e-3)");
  train->add_option("--ema", t.cnn.ema,
                    "ellipse-cnn: decay of the weights' moving average that the model keeps "
                    "(default 0.999; 0: the last iterate)");
  train
      ->add_option("--offset-box", t.offset_box,
                   "ellipse-cnn: the box whose Q the offsets' targets are taken on: gt "
                   "(default) or predicted (where it overlaps the GT box by IoU >= 0.5)")
      ->check(CLI::IsMember({"gt", "predicted"}));
  train->add_option("--seed", t.cnn.seed, "ellipse-cnn: 64-bit seed (default 1)")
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
           std::vector<std::pair<std::string, long long>>{{"--iterations", t.cnn.iterations},
                                                          {"--batch", t.cnn.batch},
                                                          {"--crop", t.cnn.crop},
                                                          {"--input-long", t.cnn.input_long},
                                                          {"--width", t.cnn.width},
                                                          {"--head", t.cnn.head},
                                                          {"--threads", t.threads}}) {
        argv.insert(argv.end(), {flag, std::to_string(v)});
      }
      char lr[32], ema[32];
      std::snprintf(lr, sizeof lr, "%.6g", t.cnn.lr);
      std::snprintf(ema, sizeof ema, "%.6g", t.cnn.ema);
      argv.insert(argv.end(), {"--lr", lr, "--ema", ema, "--seed", std::to_string(t.cnn.seed)});
    }
    return RunTrain(t, ShellCommand(argv));
  };

  static CalibrateArgs c;
  CLI::App* cal =
      app.add_subcommand("calibrate-detector",
                         "Recalibrate ellipse-cnn's offset sigmas on validation datasets (a "
                         "factor per category and offset; weights unchanged)");
  cal->add_option("--method", c.method, "ellipse-cnn")->required();
  cal->add_option("--model", c.model, "Model to recalibrate (default: bundled)");
  cal->add_option("--data", c.data, "Validation dataset folder (repeatable; never a test set)")
      ->required();
  cal->add_option("--out", c.out, "Recalibrated model file")->required();
  cal->add_option("--coverage", c.coverage,
                  "Share of validation errors within one sigma (default "
                  "0.6827, a Gaussian's)");
  cal->add_option("--threads", c.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  cal->add_flag("--no-flip-test", c.no_flip_test,
                "Fit on one-pass detections, for detect --no-flip-test (default: the flip test, "
                "as detect)");
  verbs[cal] = [] {
    std::vector<std::string> argv = {"occbench", "calibrate-detector", "--method", c.method};
    if (!c.model.empty()) argv.insert(argv.end(), {"--model", c.model});
    for (const std::string& x : c.data) argv.insert(argv.end(), {"--data", x});
    char cov[32];
    std::snprintf(cov, sizeof cov, "%.6g", c.coverage);
    argv.insert(argv.end(), {"--out", c.out, "--coverage", cov});
    if (c.no_flip_test) argv.push_back("--no-flip-test");
    return RunCalibrate(c, ShellCommand(argv));
  };
}

}  // namespace occ::app
