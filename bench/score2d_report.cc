#include "bench/score2d_report.h"

#include <cmath>
#include <cstdio>

#include "dataset/estimates_file.h"
#include "dataset/manifest.h"
#include "occbench/version.h"

namespace occ {
namespace {

Json Num(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json List(const std::vector<double>& v) {
  Json out = Json::array();
  for (double x : v) out.push_back(Num(x));
  return out;
}

Json MetricsJson(const Metrics2d& m) {
  return {{"AP_star", Num(m.AP_star)},
          {"AP80", Num(m.AP80)},
          {"MR_star", Num(m.MR_star)},
          {"MR80", Num(m.MR80)},
          {"APtheta_star", Num(m.APtheta_star)},
          {"AP_per_iou", List(m.ap)},
          {"MR_per_iou", List(m.mr)},
          {"APtheta_per_angle", List(m.ap_theta)},
          {"gts", m.gts},
          {"classes", m.classes}};
}

std::string Cell(double v) {
  char buf[32];
  if (!std::isfinite(v)) return "     -";
  std::snprintf(buf, sizeof buf, "%6.1f", v);
  return buf;
}

std::string Row(const std::string& label, const Metrics2d& m) {
  char head[48];
  std::snprintf(head, sizeof head, "%-12s %6d ", label.c_str(), m.gts);
  return head + Cell(m.AP_star) + " " + Cell(m.AP80) + " " + Cell(m.MR_star) + " " + Cell(m.MR80) +
         " " + Cell(m.APtheta_star) + "\n";
}

}  // namespace

DetectionScoreRun ScoreDetectionsFile(const std::filesystem::path& data,
                                      const std::filesystem::path& detections,
                                      const Score2dOptions& options) {
  DetectionScoreRun run;
  run.options = options;
  run.dataset = DatasetHash(data);
  const std::map<int, SceneAnnotations> scenes = ReadAllScenes(data);
  const DetectionsFile f = ReadDetections(detections);
  run.by_category = CarriesCategories(f);
  ModelCategories categories;
  if (run.by_category) categories = ReadModelCategories(data);
  CheckDetectionsMatch(f, detections.string(), run.dataset, scenes, &categories);
  run.method = f.method;
  run.score = ScoreDetections(f.detections, scenes, options, &categories);
  bool has_sigma = false;
  for (const Detection& d : f.detections) has_sigma |= d.sigma || d.sigma_obs;
  if (has_sigma) {
    std::vector<GtItem> gts = CollectGt2d(scenes);
    std::vector<Detection> dets = f.detections;
    if (run.by_category) ToCategoryClasses(categories, &gts, &dets);
    run.calibration = CalibrateDetections(gts, dets);
  }
  return run;
}

ResultFile DetectionResult(const DetectionScoreRun& run, const std::string& detections_path,
                           const std::string& command) {
  ResultFile r;
  r.task = "detection2d";
  r.method = run.method;
  r.dataset = run.dataset;
  r.command = command;
  r.occbench_version = OCCBENCH_VERSION_STRING;
  r.params = {{"detections", detections_path},
              {"iou_thresholds", run.options.iou_thresholds},
              {"angle_thresholds_deg", run.options.angle_thresholds_deg},
              {"angle_iou", run.options.angle_iou},
              {"max_dets", run.options.max_dets},
              {"images", run.score.images},
              {"num_detections", run.score.detections}};
  if (run.by_category) r.params["classes_by"] = "category";
  r.metrics = MetricsJson(run.score.overall);
  if (!run.score.bins.empty()) {
    r.params["by"] = "visibility";
    r.params["bin_width"] = run.options.bin_width;
    Json bins = Json::array();
    for (const VisibilityBin& b : run.score.bins) {
      Json j = MetricsJson(b.metrics);
      j["range"] = {b.lo, b.hi};
      bins.push_back(j);
    }
    r.breakdowns["visibility"] = bins;
  }
  if (run.calibration) {
    const Calibration& c = *run.calibration;
    r.extra["calibration"] = {{"match_iou", c.match_iou},
                              {"matched", c.matched},
                              {"with_sigma", c.with_sigma},
                              {"within_one_sigma",
                               {{"dx", c.within_one_sigma[0]},
                                {"dy", c.within_one_sigma[1]},
                                {"da", c.within_one_sigma[2]},
                                {"db", c.within_one_sigma[3]},
                                {"dtheta", c.within_one_sigma[4]},
                                {"ds", c.within_one_sigma[5]}}},
                              {"with_sigma_obs", c.with_sigma_obs},
                              {"spearman_sigma_obs_divergence", Num(c.spearman)},
                              {"mean_divergence", Num(c.mean_divergence)}};
  }
  return r;
}

std::string FormatDetectionTable(const DetectionScoreRun& run) {
  std::string out = "method " + run.method + ": " + std::to_string(run.score.detections) +
                    " detections, " + std::to_string(run.score.images) + " images" +
                    (run.by_category ? ", classes by category" : "") + "\n";
  out += "subset          GTs    AP*   AP80    MR*   MR80   APt*\n";
  out += Row("all", run.score.overall);
  for (const VisibilityBin& b : run.score.bins) {
    char label[32];
    std::snprintf(label, sizeof label, "vis %.2f-%.2f", b.lo, b.hi);
    out += Row(label, b.metrics);
  }
  if (run.calibration) {
    const Calibration& c = *run.calibration;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "calibration (%d matched at IoU>=%.2f, %d with sigma): "
                  "within 1 sigma dx %.3f dy %.3f da %.3f db %.3f dtheta %.3f "
                  "ds %.3f; spearman(sigma_obs, divergence) %.3f\n",
                  c.matched, c.match_iou, c.with_sigma, c.within_one_sigma[0],
                  c.within_one_sigma[1], c.within_one_sigma[2], c.within_one_sigma[3],
                  c.within_one_sigma[4], c.within_one_sigma[5], c.spearman);
    out += buf;
  }
  return out;
}

Json DetectionValidationMetrics(const std::filesystem::path& dir,
                                const std::vector<Detection>& dets) {
  const std::map<int, SceneAnnotations> scenes = ReadAllScenes(dir);
  const ModelCategories categories = ReadModelCategories(dir);
  Score2dOptions half;
  half.iou_thresholds = {0.5};
  const Score2d s50 = ScoreDetections(dets, scenes, half, &categories);
  const Score2d s = ScoreDetections(dets, scenes, {}, &categories);
  return {{"AP50", s50.overall.AP_star}, {"AP_star", s.overall.AP_star}};
}

}  // namespace occ
