#include "perf/perf.h"

#include <Eigen/Geometry>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "geometry/iou.h"
#include "geometry/mvee.h"
#include "perf/cgal_reference.h"
#include "perf/estimator_perf.h"
#include "perf/pipeline_perf.h"
#include "perf/renderer_perf.h"
#include "perf/timing.h"
#include "scenes/bundled_models.h"

namespace occ {
namespace {

class Printer {
 public:
  Printer(const PerfOptions& o, std::ostream& out) : options_(o), out_(out) {}
  bool Wants(const std::string& name) const {
    return options_.filter.empty() || name.find(options_.filter) != std::string::npos;
  }
  void Figure(const std::string& name, double value, const char* unit) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", value);
    out_ << name << ": " << buf << " " << unit << "\n";
    out_.flush();
  }

 private:
  const PerfOptions& options_;
  std::ostream& out_;
};

// MVEE of each real model's raw vertices: ours against CGAL's
// Approximate_min_ellipsoid_d (eps 1e-3), in the same run.
int MveeCases(const PerfOptions& o, Printer& p) {
  int cases = 0;
  for (const BundledModel& bm : BundledModels()) {
    const std::string key = "mvee_" + bm.name;
    if (!p.Wants(key)) continue;
    const std::vector<Eigen::Vector3d> pts = LoadBundledModel(bm.name, o.models_dir).AllVertices();
    MveeResult ours;
    const double ms_ours = MedianMs(o.repeats, [&] { ours = ComputeMvee(pts); });
    Ellipsoid cgal;
    const double ms_cgal =
        MedianMs(std::max(1, o.repeats / 3), [&] { cgal = CgalApproximateMvee(pts, 1e-3); });
    p.Figure(key + "_vertices", static_cast<double>(pts.size()), "count");
    p.Figure(key + "_hull_vertices", ours.hull_vertices, "count");
    p.Figure(key + "_time", ms_ours, "ms");
    p.Figure("cgal_" + key + "_time", ms_cgal, "ms");
    p.Figure(key + "_speedup_vs_cgal", ms_cgal / ms_ours, "x");
    p.Figure(key + "_volume_ratio_vs_cgal", ours.ellipsoid.volume() / cgal.volume(), "ratio");
    ++cases;
  }
  return cases;
}

// Per-call cost of the IoU routines on random pairs of overlapping shapes.
int IouCases(const PerfOptions& o, Printer& p) {
  int cases = 0;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  if (p.Wants("ellipse_iou")) {
    std::vector<std::pair<Ellipse, Ellipse>> pairs(2000);
    for (auto& [e1, e2] : pairs) {
      e1 = Canonical(
          {U(rng) * 10, U(rng) * 10, 5 + 20 * U(rng), 2 + 10 * U(rng), kPi * (U(rng) - 0.5)});
      e2 = Canonical({e1.cx + 8 * (U(rng) - 0.5), e1.cy + 8 * (U(rng) - 0.5), 5 + 20 * U(rng),
                      2 + 10 * U(rng), kPi * (U(rng) - 0.5)});
    }
    double sink = 0;
    const double ms = MedianMs(o.repeats, [&] {
      for (const auto& [e1, e2] : pairs) sink += EllipseIoU(e1, e2);
    });
    p.Figure("ellipse_iou_per_call", 1e3 * ms / pairs.size(), "us");
    if (sink < 0) p.Figure("sink", sink, "");
    ++cases;
  }
  if (p.Wants("ellipsoid_iou")) {
    std::vector<std::pair<Ellipsoid, Ellipsoid>> pairs(50);
    for (auto& [e1, e2] : pairs) {
      e1.axes = Eigen::Vector3d(30 + 20 * U(rng), 20 + 10 * U(rng), 10 + 10 * U(rng));
      e2 = e1;
      e2.center = Eigen::Vector3d(U(rng), U(rng), U(rng)) * 10;
      e2.R = Eigen::AngleAxisd(U(rng), Eigen::Vector3d(U(rng), U(rng), 1).normalized())
                 .toRotationMatrix();
      e2 = Canonical(e2);
      e1 = Canonical(e1);
    }
    double sink = 0;
    const double ms = MedianMs(std::max(1, o.repeats / 2), [&] {
      for (const auto& [e1, e2] : pairs) sink += EllipsoidIoU(e1, e2);
    });
    p.Figure("ellipsoid_iou_per_call", ms / pairs.size(), "ms");
    if (sink < 0) p.Figure("sink", sink, "");
    ++cases;
  }
  return cases;
}

}  // namespace

int RunPerf(const PerfOptions& options, std::ostream& out) {
  Printer p(options, out);
  int cases = 0;
  cases += MveeCases(options, p);
  cases += IouCases(options, p);
  cases += EstimatorPerfCases(options, [&p](const std::string& name, double value,
                                            const char* unit) { p.Figure(name, value, unit); });
  cases += RendererPerfCases(options, [&p](const std::string& name, double value,
                                           const char* unit) { p.Figure(name, value, unit); });
  cases += PipelinePerfCases(options, [&p](const std::string& name, double value,
                                           const char* unit) { p.Figure(name, value, unit); });
  return cases;
}

}  // namespace occ
