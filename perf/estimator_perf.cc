#include "perf/estimator_perf.h"

#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "estimator/estimator.h"
#include "geometry/iou.h"
#include "perf/timing.h"
#include "scenes/trajectory.h"

namespace occ {
namespace {

struct Case {
  Ellipsoid gt;
  Track track;
};

Case NoisyCase(uint64_t seed, int views) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> N(0, 1);
  Case c;
  c.gt.center = Eigen::Vector3d(U(rng) - 0.5, U(rng) - 0.5, U(rng)) * 100;
  c.gt.axes = Eigen::Vector3d(40 + 20 * U(rng), 30 + 10 * U(rng), 20);
  c.gt.R = Eigen::AngleAxisd(U(rng) * kPi, Eigen::Vector3d(U(rng), U(rng), 1).normalized())
               .toRotationMatrix();
  c.gt = Canonical(c.gt);
  c.track.width = 640;
  c.track.height = 480;
  for (int i = 0; i < views; ++i) {
    const double phi = 2 * kPi * i / views;
    Observation o;
    o.im_id = i;
    o.camera = LookAt(c.gt.center + Eigen::Vector3d(600 * std::cos(phi), 600 * std::sin(phi), 300),
                      c.gt.center, Intrinsics(600, 600, 320, 240));
    const Projection p = ProjectEllipsoid(c.gt, o.camera);
    if (!p.ellipse) continue;
    const Ellipse exact = *p.ellipse;
    const Eigen::Vector4d box = BoundingBox(exact);
    const double keep = 0.5 + 0.5 * U(rng);
    o.q = SquareFromBox({box(0), box(1), keep * box(2), keep * box(3)});
    std::array<double, 6> sigma = {0.01, 0.01, 0.03, 0.03, 0.01, 0.02};
    for (double& s : sigma) s *= 1 + 3 * (1 - keep);
    o.sigma = sigma;
    const Offsets clean = OffsetsFromEllipse(exact, *o.q);
    double sum = 0;
    for (int draw = 0; draw < 32; ++draw) {
      Offsets d = clean;
      for (int k = 0; k < 6; ++k) d[k] += sigma[k] * N(rng);
      const std::optional<Ellipse> e = EllipseFromOffsets(d, *o.q);
      const double kl = e ? NormalisedDivergence(exact, *e, *o.q) : 0;
      sum += kl * kl;
    }
    o.sigma_obs = std::sqrt(sum / 32);
    Offsets d = clean;
    for (int k = 0; k < 6; ++k) d[k] += sigma[k] * N(rng);
    o.offsets = d;
    o.ellipse = EllipseFromOffsets(d, *o.q);
    if (!o.ellipse) continue;
    const Eigen::Vector4d b = BoundingBox(*o.ellipse);
    o.bbox = Eigen::Vector4d(b(0) + 0.5, b(1) + 0.5, b(2) - 1, b(3) - 1);
    c.track.views.push_back(o);
  }
  return c;
}

}  // namespace

int EstimatorPerfCases(const PerfOptions& options, const PerfFigure& figure) {
  if (!options.filter.empty() &&
      std::string("estimator").find(options.filter) == std::string::npos &&
      options.filter.find("estimator") == std::string::npos) {
    return 0;
  }
  using Clock = std::chrono::steady_clock;
  const auto ms_since = [](Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  };
  // One object in 100 views: every method in turn in each round (kCalls
  // calls each, timed one by one: a round's figure is their median, so that
  // a call the scheduler preempts on a loaded machine does not count),
  // the median over the rounds.
  constexpr int kCalls = 5;
  const Case one = NoisyCase(1, 100);
  const std::vector<EstimationMethod> methods = AllEstimationMethods();
  std::vector<EstimateOutcome> out(methods.size());
  std::vector<std::vector<double>> ms(methods.size());
  for (size_t m = 0; m < methods.size(); ++m) out[m] = Estimate(methods[m], one.track);
  for (int round = 0; round < std::max(1, options.repeats); ++round) {
    for (size_t m = 0; m < methods.size(); ++m) {
      std::vector<double> calls;
      for (int k = 0; k < kCalls; ++k) {
        const Clock::time_point t0 = Clock::now();
        out[m] = Estimate(methods[m], one.track);
        calls.push_back(ms_since(t0));
      }
      ms[m].push_back(Median(calls));
    }
  }
  for (size_t m = 0; m < methods.size(); ++m) {
    std::string name = ToString(methods[m]);
    for (char& ch : name) ch = ch == '-' ? '_' : ch;
    figure("estimator_" + name + "_100_views_ms", Median(ms[m]), "ms");
    if (methods[m] == EstimationMethod::kEVarKl) {
      figure("estimator_evar_kl_100_views_o3d",
             out[m].ok ? 100 * EllipsoidIoU(one.gt, out[m].ellipsoid) : 0, "%");
    }
  }
  // A cups-sized scene, 2 threads and 1 in turn in each round.
  std::vector<Track> scene;
  for (int i = 0; i < 19; ++i) scene.push_back(NoisyCase(100 + i, 60).track);
  const int threads[2] = {2, 1};
  std::vector<double> scene_ms[2];
  for (int round = -1; round < std::max(1, options.repeats / 2); ++round) {
    for (int t = 0; t < 2; ++t) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads[t]);
      const Clock::time_point t0 = Clock::now();
      EstimateAll(EstimationMethod::kEVarKl, scene);
      if (round >= 0) scene_ms[t].push_back(ms_since(t0));  // round -1: warm-up
    }
  }
  figure("estimator_evar_kl_scene_2_threads_ms", Median(scene_ms[0]), "ms");
  figure("estimator_evar_kl_scene_1_thread_ms", Median(scene_ms[1]), "ms");
  return 1;
}

}  // namespace occ
