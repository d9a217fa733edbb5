#include "estimator/refine.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "estimator/sensor_model.h"

namespace occ::internal {
namespace {

using Params = std::array<double, 9>;

std::array<double, 12> RowMajorP(const Camera& camera) {
  const Eigen::Matrix<double, 3, 4> P = camera.P();
  std::array<double, 12> out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) out[4 * r + c] = P(r, c);
  }
  return out;
}

// The ellipsoid's projection from the parameter block.
template <typename T>
bool ProjectParams(const T* x, const double* P, ConicShape<T>* s) {
  using std::exp;
  T R[9];
  ceres::AngleAxisToRotationMatrix(x, ceres::RowMajorAdapter3x3(R));
  const T ax2[3] = {exp(T(2) * x[6]), exp(T(2) * x[7]), exp(T(2) * x[8])};
  return ProjectToShape(R, x + 3, ax2, P, s);
}

template <bool kWithKl>
struct OffsetCost {
  static constexpr int kResiduals = kWithKl ? 7 : 6;

  template <typename T>
  bool operator()(const T* x, T* r) const {
    ConicShape<T> s;
    if (!ProjectParams(x, P.data(), &s)) return false;
    T off[6];
    if (!ShapeToOffsets(s, q, off)) return false;
    for (int k = 0; k < 6; ++k) {
      const T diff = k == kDtheta ? RectifiedThetaDiff(T(det[k]), off[k])
                                  : T(det[k]) - off[k];
      r[k] = diff * T(inv_sigma[k]);
    }
    if constexpr (kWithKl) r[6] = KlToDetection(s, gauss) * T(inv_sigma_obs);
    return true;
  }

  std::array<double, 12> P;
  Square q;
  Offsets det;
  std::array<double, 6> inv_sigma;
  DetectedGaussian gauss;
  double inv_sigma_obs = 0;
};

struct BoxCost {
  template <typename T>
  bool operator()(const T* x, T* r) const {
    using std::sqrt;
    ConicShape<T> s;
    if (!ProjectParams(x, P.data(), &s)) return false;
    const T hw = sqrt(s.s00), hh = sqrt(s.s11);
    T edge[4] = {s.cx - hw, s.cy - hh, s.cx + hw, s.cy + hh};
    for (int k = 0; k < 4; ++k) {
      if (clip)
        edge[k] = std::min(std::max(edge[k], T(lo[k % 2])), T(hi[k % 2]));
      r[k] = edge[k] - T(det[k]);
    }
    return true;
  }

  std::array<double, 12> P;
  std::array<double, 4> det;  // x0, y0, x1, y1
  bool clip = false;
  double lo[2] = {0, 0}, hi[2] = {0, 0};
};

Params ToParams(const Ellipsoid& e) {
  Eigen::Matrix3d R = e.R;
  if (R.determinant() < 0) R.col(2) *= -1;
  const Eigen::AngleAxisd aa(R);
  const Eigen::Vector3d v = aa.angle() * aa.axis();
  Params x;
  for (int k = 0; k < 3; ++k) {
    x[k] = v(k);
    x[3 + k] = e.center(k);
    x[6 + k] = std::log(e.axes(k));
  }
  return x;
}

std::optional<Ellipsoid> FromParams(const Params& x) {
  for (double v : x) {
    if (!std::isfinite(v)) return std::nullopt;
  }
  Ellipsoid e;
  const Eigen::Vector3d v(x[0], x[1], x[2]);
  const double angle = v.norm();
  e.R = angle > 0 ? Eigen::AngleAxisd(angle, v / angle).toRotationMatrix()
                  : Eigen::Matrix3d::Identity();
  e.center = Eigen::Vector3d(x[3], x[4], x[5]);
  e.axes = Eigen::Vector3d(std::exp(x[6]), std::exp(x[7]), std::exp(x[8]));
  if (!e.axes.allFinite() || !(e.axes.minCoeff() > 0)) return std::nullopt;
  return Canonical(e);
}

std::optional<Ellipsoid> Solve(ceres::Problem& problem, Params& x,
                               const EstimatorOptions& options,
                               std::string* reason) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-10;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    *reason = "refinement failed: " + summary.message;
    return std::nullopt;
  }
  std::optional<Ellipsoid> e = FromParams(x);
  if (!e) *reason = "refinement diverged (non-finite parameters)";
  return e;
}

}  // namespace

DetectedGaussian GaussianOfEllipse(const Ellipse& e) {
  DetectedGaussian g;
  g.mx = e.cx;
  g.my = e.cy;
  const Eigen::Matrix2d S = ShapeMatrix(e);
  const Eigen::Matrix2d I = S.inverse();
  g.i00 = I(0, 0);
  g.i01 = I(0, 1);
  g.i11 = I(1, 1);
  g.log_det = std::log(S.determinant());
  return g;
}

std::optional<Ellipsoid> RefineOffsets(const Track& track,
                                       const Ellipsoid& init, bool with_kl,
                                       const EstimatorOptions& options,
                                       std::string* reason) {
  Params x = ToParams(init);
  ceres::Problem problem;
  for (const Observation& o : track.views) {
    const Offsets det =
        o.offsets ? *o.offsets : OffsetsFromEllipse(*o.ellipse, *o.q);
    std::array<double, 6> inv_sigma;
    for (int k = 0; k < 6; ++k) {
      inv_sigma[k] = 1 / std::max((*o.sigma)[k], options.min_sigma);
    }
    const std::optional<Ellipse> detected =
        o.offsets ? EllipseFromOffsets(*o.offsets, *o.q) : o.ellipse;
    if (!detected) {
      *reason = "view " + std::to_string(o.im_id) + ": offsets give no ellipse";
      return std::nullopt;
    }
    if (with_kl) {
      auto* cost = new OffsetCost<true>{
          RowMajorP(o.camera),
          *o.q,
          det,
          inv_sigma,
          GaussianOfEllipse(*detected),
          1 / std::max(*o.sigma_obs, options.min_sigma_obs)};
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<OffsetCost<true>, 7, 9>(cost),
          nullptr, x.data());
    } else {
      auto* cost = new OffsetCost<false>{RowMajorP(o.camera), *o.q, det,
                                         inv_sigma,           {},   0};
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<OffsetCost<false>, 6, 9>(cost),
          nullptr, x.data());
    }
  }
  return Solve(problem, x, options, reason);
}

std::optional<Ellipsoid> RefineBoxes(const Track& track, const Ellipsoid& init,
                                     const EstimatorOptions& options,
                                     std::string* reason) {
  Params x = ToParams(init);
  ceres::Problem problem;
  for (const Observation& o : track.views) {
    auto* cost = new BoxCost;
    cost->P = RowMajorP(o.camera);
    const Eigen::Vector4d edges = BoxEdges(o.bbox);
    cost->det = {edges(0), edges(1), edges(2), edges(3)};
    // Pixel centres at integers: the image spans [-0.5, W - 0.5].
    cost->clip = track.width > 0 && track.height > 0;
    cost->lo[0] = cost->lo[1] = -0.5;
    cost->hi[0] = track.width - 0.5;
    cost->hi[1] = track.height - 0.5;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<BoxCost, 4, 9>(cost), nullptr,
        x.data());
  }
  return Solve(problem, x, options, reason);
}

}  // namespace occ::internal
