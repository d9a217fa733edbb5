#include "perf/perf.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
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

// Wall-clock and thread CPU milliseconds of one call of fn.
struct CallMs {
  double wall = 0, cpu = 0;
};
double ThreadCpuMs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * t.tv_sec + 1e-6 * t.tv_nsec;
}
template <typename Fn>
CallMs TimeCall(Fn&& fn) {
  const double c0 = ThreadCpuMs();
  const auto t0 = std::chrono::steady_clock::now();
  fn();
  const auto t1 = std::chrono::steady_clock::now();
  return {std::chrono::duration<double, std::milli>(t1 - t0).count(), ThreadCpuMs() - c0};
}

// MVEE of each bundled model's raw vertices: ours against CGAL's
// Approximate_min_ellipsoid_d (eps 1e-3), in interleaved rounds: one warm-up
// call each, then per round kMveeCalls calls of ours (the round's figure
// their median) and one of CGAL's; the medians over options.repeats rounds,
// of the wall-clock time and of the thread's CPU time (which a loaded
// machine's scheduler does not inflate; both are single-threaded). The
// hull's vertex count is printed for reference (computed apart, untimed:
// the MVEE does not build the hull).
int MveeCases(const PerfOptions& o, Printer& p) {
  constexpr int kMveeCalls = 9;
  int cases = 0;
  for (const BundledModel& bm : BundledModels()) {
    const std::string key = "mvee_" + bm.name;
    if (!p.Wants(key)) continue;
    const std::vector<Eigen::Vector3d> pts = LoadBundledModel(bm.name, o.models_dir).AllVertices();
    MveeResult ours = ComputeMvee(pts);
    Ellipsoid cgal = CgalApproximateMvee(pts, 1e-3);
    std::vector<double> wall_ours, cpu_ours, wall_cgal, cpu_cgal;
    for (int round = 0; round < std::max(1, o.repeats); ++round) {
      std::vector<double> wall, cpu;
      for (int k = 0; k < kMveeCalls; ++k) {
        const CallMs t = TimeCall([&] { ours = ComputeMvee(pts); });
        wall.push_back(t.wall);
        cpu.push_back(t.cpu);
      }
      wall_ours.push_back(Median(wall));
      cpu_ours.push_back(Median(cpu));
      const CallMs t = TimeCall([&] { cgal = CgalApproximateMvee(pts, 1e-3); });
      wall_cgal.push_back(t.wall);
      cpu_cgal.push_back(t.cpu);
    }
    const double t_ours = Median(wall_ours), t_cgal = Median(wall_cgal);
    p.Figure(key + "_vertices", static_cast<double>(pts.size()), "count");
    p.Figure(key + "_hull_vertices", static_cast<double>(ConvexHullVertices(pts).size()), "count");
    p.Figure(key + "_working_set", ours.working_set, "count");
    p.Figure(key + "_time", t_ours, "ms");
    p.Figure("cgal_" + key + "_time", t_cgal, "ms");
    p.Figure(key + "_speedup_vs_cgal", t_cgal / t_ours, "x");
    p.Figure(key + "_cpu_speedup_vs_cgal", Median(cpu_cgal) / Median(cpu_ours), "x");
    p.Figure(key + "_volume_ratio_vs_cgal", ours.ellipsoid.volume() / cgal.volume(), "ratio");
    double worst = 0;
    for (const Eigen::Vector3d& v : pts) {
      worst = std::max(worst, NormalisedRadiusSquared(ours.ellipsoid, v));
    }
    p.Figure(key + "_max_normalised_radius_squared", worst, "ratio");  // <= 1: all inside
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
