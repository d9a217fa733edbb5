#include "perf/pipeline_perf.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dataset/json_util.h"
#include "dataset/layout.h"
#include "detector/cnn/cnn_detect.h"
#include "detector/cnn/cnn_train.h"
#include "detector/detect.h"
#include "generator/bop_annotate.h"
#include "generator/config.h"
#include "generator/generator.h"
#include "perf/timing.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// A folder under the system's temporary directory, removed with its
// contents when this goes out of scope.
class ScratchDir {
 public:
  ScratchDir()
      : path_(fs::temp_directory_path() / ("occbench-perf-" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// ellipse-cnn on the duck set: a training iteration at the default options
// (25 iterations on the set, the loop's own time), and detection with the
// bundled model (or, in a build without one, the model those iterations
// made: the same network, so the same cost) at 2 threads, images/s over
// RunCnnDetector's own time (PNG decoding included), median of
// options.repeats runs after a warm-up.
int CnnCases(const fs::path& data, const fs::path& scratch, const PerfOptions& options,
             const PerfFigure& figure, bool want_cnn, bool want_train) {
  int cases = 0;
  cnn::CnnTrainOptions t;
  t.data = {data};
  t.out = scratch / "cnn.pt";
  t.iterations = 25;
  t.threads = 2;
  const cnn::CnnTrainSummary ts = cnn::TrainCnn(t);
  if (want_train) {
    figure("pipeline_train_ellipse_cnn_iteration_ms", 1000 * ts.seconds / t.iterations, "ms");
    figure("pipeline_train_ellipse_cnn_batch", t.batch, "images");
    ++cases;
  }
  if (!want_cnn) return cases;
  cnn::CnnDetectOptions d;
  d.threads = 2;
  figure("pipeline_detect_ellipse_cnn_bundled_model", cnn::HasDefaultCnnModel() ? 1 : 0, "bool");
  if (!cnn::HasDefaultCnnModel()) d.model = t.out;
  std::vector<double> rate;
  for (int r = 0; r <= std::max(1, options.repeats / 2); ++r) {
    cnn::CnnDetectSummary s;
    cnn::RunCnnDetector(data, d, &s);
    if (r > 0) rate.push_back(s.images / s.seconds);
  }
  figure("pipeline_detect_ellipse_cnn_images_per_s", Median(rate), "images/s");
  return cases + 1;
}

// LM-O's size: one scene of 1214 images at 640x480 with 8 objects in each,
// as a BOP dataset (occbench's files and cam_R_w2c/cam_t_w2c removed), so
// that annotate derives every camera and groups every GT.
constexpr char kLmoSizeConfig[] = R"({
  "name": "lmo-size", "split": "test", "seed": 3, "scenes": 1,
  "image": {"width": 640, "height": 480, "hfov_deg": 55, "rgb_samples": 1},
  "objects": [
    {"model": "duck", "size_mm": 110, "count": 1, "role": "target"},
    {"model": ["cup", "fruit", "teapot", "wuson"], "size_mm": 110, "count": 7, "role": "distractor"}
  ],
  "layout": {"kind": "table", "radius_mm": 260, "gap_mm": 4, "compact": true, "targets_first": true},
  "camera": {"trajectory": "hemisphere", "views": 1214, "radius_mm": [650, 800],
             "elevation_range_deg": [15, 45]},
  "visibility": {"mode": "none"},
  "background": {"kind": "pattern"}
})";

void StripToBop(const fs::path& root) {
  fs::remove(root / kDatasetJsonName);
  fs::remove(root / kManifestName);
  for (const auto& scene : fs::directory_iterator(root / "test")) {
    fs::remove(scene.path() / kSceneGtEllipseName);
    fs::remove(scene.path() / kSceneGtEllipsoidName);
    const fs::path cam_path = scene.path() / kSceneCameraName;
    Json cams = LoadJsonFile(cam_path);
    for (auto& [k, v] : cams.items()) {
      v.erase("cam_R_w2c");
      v.erase("cam_t_w2c");
    }
    WriteFile(cam_path, cams.dump());
  }
  const fs::path info_path = ModelsInfoPath(root);
  Json info = LoadJsonFile(info_path);
  for (auto& [k, v] : info.items()) v.erase("mvee");
  WriteFile(info_path, info.dump());
}

// pipeline_annotate_lmo_size_s: `annotate --bop` of an LM-O-sized dataset
// (generated here first, not timed) at 2 threads, hard links and the
// manifest included; median of options.repeats / 3 (at least 1) runs.
int AnnotateCases(const fs::path& scratch, const PerfOptions& options, const PerfFigure& figure) {
  const fs::path bop = scratch / "lmo-size";
  GenerateOptions g;
  g.threads = 2;
  g.out = bop.string();
  const GenerateSummary gs =
      Generate(ParseGeneratorConfig(Json::parse(kLmoSizeConfig), "lmo-size"), g);
  StripToBop(bop);
  AnnotateBopOptions a;
  a.bop = bop.string();
  a.out = (scratch / "lmo-size-annotated").string();
  a.threads = 2;
  a.force = true;
  std::vector<double> seconds;
  AnnotateBopSummary s;
  for (int r = 0; r < std::max(1, options.repeats / 3); ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    s = AnnotateBop(a);
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  figure("pipeline_annotate_lmo_size_images", gs.images, "count");
  figure("pipeline_annotate_lmo_size_gts", s.gts, "count");
  figure("pipeline_annotate_lmo_size_s", Median(seconds), "s");
  return 1;
}

}  // namespace

int PipelinePerfCases(const PerfOptions& options, const PerfFigure& figure) {
  const std::vector<std::pair<Method, std::string>> methods = {
      {Method::kBbox, "bbox"}, {Method::kMaskfit, "maskfit"}, {Method::kEllipseUnc, "ellipse-unc"}};
  const auto wants = [&](const std::string& name) {
    return options.filter.empty() || name.find(options.filter) != std::string::npos;
  };
  // Generation: duck (its dataset also feeds the detectors), cups and
  // duck-train (issue 17), interleaved within each round.
  const std::vector<std::pair<std::string, std::string>> presets = {
      {"duck", "duck"}, {"cups", "cups"}, {"duck-train", "duck_train"}};
  std::vector<bool> want_preset;
  bool want_generate = false;
  for (const auto& [preset, key] : presets) {
    want_preset.push_back(wants("pipeline_generate_" + key + "_images_per_s"));
    want_generate |= want_preset.back();
  }
  bool want_detect = false;
  for (const auto& m : methods)
    want_detect |= wants("pipeline_detect_" + m.second + "_instances_per_s");
  const bool want_cnn = wants("pipeline_detect_ellipse_cnn_images_per_s");
  const bool want_train = wants("pipeline_train_ellipse_cnn_iteration_ms");
  const bool want_annotate = wants("pipeline_annotate_lmo_size_s");
  if (!want_generate && !want_detect && !want_cnn && !want_train && !want_annotate) return 0;

  ScratchDir scratch;
  int annotate_cases = 0;
  if (want_annotate) annotate_cases = AnnotateCases(scratch.path(), options, figure);
  if (!want_generate && !want_detect && !want_cnn && !want_train) return annotate_cases;
  GenerateOptions g;
  g.threads = 2;
  g.force = true;
  // The duck dataset always (the detectors read it); more runs, and the
  // other presets, when they are figures.
  want_preset[0] = true;
  const int generate_runs = want_generate ? std::max(1, options.repeats / 3) : 1;
  std::vector<std::vector<double>> rates(presets.size()), cpu(presets.size()),
      cpu_per_wall(presets.size());
  const fs::path data = scratch.path() / "duck";
  for (int r = 0; r < generate_runs; ++r) {
    for (size_t k = 0; k < presets.size(); ++k) {
      if (!want_preset[k]) continue;
      const GeneratorConfig config = LoadPreset(presets[k].first);
      g.out = (scratch.path() / presets[k].first).string();
      const double c0 = CpuSeconds();
      const auto t0 = std::chrono::steady_clock::now();
      const GenerateSummary s = Generate(config, g);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      cpu[k].push_back(CpuSeconds() - c0);
      cpu_per_wall[k].push_back(cpu[k].back() / wall);
      rates[k].push_back(s.images / wall);
    }
  }
  int cases = annotate_cases;
  for (size_t k = 0; k < presets.size(); ++k) {
    const std::string key = "pipeline_generate_" + presets[k].second;
    if (!wants(key + "_images_per_s")) continue;
    figure(key + "_images_per_s", Median(rates[k]), "images/s");
    figure(key + "_cpu_s", Median(cpu[k]), "s");
    figure(key + "_cpu_per_wall", Median(cpu_per_wall[k]), "x");
    ++cases;
  }
  if (want_cnn || want_train)
    cases += CnnCases(data, scratch.path(), options, figure, want_cnn, want_train);
  if (!want_detect) return cases;

  // Interleaved rounds: every method once per round, after a warm-up round
  // that also brings the files into the page cache.
  std::map<std::string, std::vector<double>> rate;
  DetectSummary s;
  for (int round = 0; round <= std::max(1, options.repeats); ++round) {
    for (const auto& [method, name] : methods) {
      for (const int threads : {2, 1}) {
        DetectOptions o;
        o.method = method;
        o.threads = threads;
        RunDetector(data, o, &s);
        if (round > 0)
          rate[name + (threads == 2 ? "" : "_1_thread")].push_back(s.instances / s.seconds);
      }
    }
  }
  figure("pipeline_detect_images", s.images, "count");
  figure("pipeline_detect_instances", s.instances, "count");
  for (const auto& [method, name] : methods) {
    const std::string key = "pipeline_detect_" + name + "_instances_per_s";
    if (!wants(key)) continue;
    figure(key, Median(rate[name]), "instances/s");
    figure("pipeline_detect_" + name + "_1_thread_instances_per_s",
           Median(rate[name + "_1_thread"]), "instances/s");
    ++cases;
  }
  return cases;
}

}  // namespace occ
