#include "perf/estimator_perf.h"

#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "estimator/estimator.h"
#include "geometry/iou.h"
#include "perf/timing.h"

namespace occ {
namespace {

Camera LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d(0, 0, 1)).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Camera cam;
  cam.R_w2c.row(0) = x.transpose();
  cam.R_w2c.row(1) = y.transpose();
  cam.R_w2c.row(2) = z.transpose();
  cam.t_w2c = -cam.R_w2c * eye;
  cam.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  return cam;
}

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
                      c.gt.center);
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
  const Case one = NoisyCase(1, 100);
  for (EstimationMethod m : AllEstimationMethods()) {
    std::string name = ToString(m);
    for (char& ch : name) ch = ch == '-' ? '_' : ch;
    EstimateOutcome out;
    const double ms = MedianMs(options.repeats, [&] { out = Estimate(m, one.track); });
    figure("estimator_" + name + "_100_views_ms", ms, "ms");
    if (m == EstimationMethod::kEVarKl) {
      figure("estimator_evar_kl_100_views_o3d",
             out.ok ? 100 * EllipsoidIoU(one.gt, out.ellipsoid) : 0, "%");
    }
  }
  std::vector<Track> scene;
  for (int i = 0; i < 19; ++i) scene.push_back(NoisyCase(100 + i, 60).track);
  for (int threads : {2, 1}) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
    const double ms = MedianMs(std::max(1, options.repeats / 2),
                               [&] { EstimateAll(EstimationMethod::kEVarKl, scene); });
    figure(std::string("estimator_evar_kl_scene_") + std::to_string(threads) +
               (threads == 1 ? "_thread_ms" : "_threads_ms"),
           ms, "ms");
  }
  return 1;
}

}  // namespace occ
