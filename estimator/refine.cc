#include "estimator/internal/refine.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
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

// One view's residuals from the ellipsoid's rotation R (row-major), centre
// c and squared semi-axes ax2.
template <bool kWithKl>
struct OffsetCost {
  static constexpr int kResiduals = kWithKl ? 7 : 6;

  template <typename T>
  bool operator()(const T* R, const T* c, const T* ax2, T* r) const {
    ConicShape<T> s;
    if (!ProjectToShape(R, c, ax2, P.data(), &s)) return false;
    T off[6];
    if (!ShapeToOffsets(s, q, off)) return false;
    for (int k = 0; k < 6; ++k) {
      const T diff = k == kDtheta ? RectifiedThetaDiff(T(det[k]), off[k]) : T(det[k]) - off[k];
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
  static constexpr int kResiduals = 4;

  template <typename T>
  bool operator()(const T* R, const T* c, const T* ax2, T* r) const {
    using std::sqrt;
    ConicShape<T> s;
    if (!ProjectToShape(R, c, ax2, P.data(), &s)) return false;
    const T hw = sqrt(s.s00), hh = sqrt(s.s11);
    T edge[4] = {s.cx - hw, s.cy - hh, s.cx + hw, s.cy + hh};
    for (int k = 0; k < 4; ++k) {
      if (clip) {
        edge[k] = std::min(std::max(edge[k], T(lo[k % 2])), T(hi[k % 2]));
      }
      r[k] = edge[k] - T(det[k]);
    }
    return true;
  }

  std::array<double, 12> P;
  std::array<double, 4> det;  // u0, v0, u1, v1
  bool clip = false;
  double lo[2] = {0, 0}, hi[2] = {0, 0};
};

// Every view in one residual block, so that the rotation and the axes are
// computed once per evaluation; forward-mode derivatives (Jets) over the 9
// parameters when the Jacobian is wanted.
template <typename ViewCost>
class BatchCost : public ceres::CostFunction {
 public:
  explicit BatchCost(std::vector<ViewCost> views) : views_(std::move(views)) {
    set_num_residuals(ViewCost::kResiduals * static_cast<int>(views_.size()));
    mutable_parameter_block_sizes()->push_back(9);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    if (jacobians == nullptr || jacobians[0] == nullptr) {
      return Run(x, residuals);
    }
    using J = ceres::Jet<double, 9>;
    J xj[9];
    for (int i = 0; i < 9; ++i) xj[i] = J(x[i], i);
    std::vector<J> r(num_residuals());
    if (!Run(xj, r.data())) return false;
    for (int i = 0; i < num_residuals(); ++i) {
      residuals[i] = r[i].a;
      for (int k = 0; k < 9; ++k) jacobians[0][9 * i + k] = r[i].v[k];
    }
    return true;
  }

 private:
  template <typename T>
  bool Run(const T* x, T* r) const {
    using std::exp;
    T R[9];
    ceres::AngleAxisToRotationMatrix(x, ceres::RowMajorAdapter3x3(R));
    const T ax2[3] = {exp(T(2) * x[6]), exp(T(2) * x[7]), exp(T(2) * x[8])};
    for (size_t v = 0; v < views_.size(); ++v) {
      if (!views_[v](R, x + 3, ax2, r + ViewCost::kResiduals * v)) {
        return false;
      }
    }
    return true;
  }

  std::vector<ViewCost> views_;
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

std::optional<Ellipsoid> Solve(ceres::Problem& problem, Params& x, const EstimatorOptions& options,
                               std::string* reason) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.max_num_iterations = options.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.function_tolerance = 1e-8;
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

namespace {

// Each view's eq. 12 residuals as RefineOffsets minimises them; nullopt (and
// the reason) when a view's offsets give no ellipse.
std::optional<std::vector<OffsetCost<true>>> OffsetViews(const Track& track, bool with_kl,
                                                         const EstimatorOptions& options,
                                                         std::string* reason) {
  std::vector<OffsetCost<true>> views;
  for (const Observation& o : track.views) {
    OffsetCost<true> v;
    v.P = RowMajorP(o.camera);
    v.q = *o.q;
    v.det = o.offsets ? *o.offsets : OffsetsFromEllipse(*o.ellipse, *o.q);
    for (int k = 0; k < 6; ++k) {
      v.inv_sigma[k] = 1 / std::max((*o.sigma)[k], options.min_sigma);
    }
    const std::optional<Ellipse> detected =
        o.offsets ? EllipseFromOffsets(*o.offsets, *o.q) : o.ellipse;
    if (!detected) {
      *reason = "view " + std::to_string(o.im_id) + ": offsets give no ellipse";
      return std::nullopt;
    }
    if (with_kl) {
      v.gauss = GaussianOfEllipse(*detected);
      v.inv_sigma_obs = 1 / std::max(*o.sigma_obs, options.min_sigma_obs);
    }
    views.push_back(v);
  }
  return views;
}

std::vector<OffsetCost<false>> WithoutKl(const std::vector<OffsetCost<true>>& views) {
  std::vector<OffsetCost<false>> plain;
  for (const OffsetCost<true>& v : views) {
    plain.push_back({v.P, v.q, v.det, v.inv_sigma, {}, 0});
  }
  return plain;
}

}  // namespace

std::optional<Ellipsoid> RefineOffsets(const Track& track, const Ellipsoid& init, bool with_kl,
                                       const EstimatorOptions& options, std::string* reason) {
  Params x = ToParams(init);
  std::optional<std::vector<OffsetCost<true>>> views = OffsetViews(track, with_kl, options, reason);
  if (!views) return std::nullopt;
  ceres::Problem problem;
  if (with_kl) {
    problem.AddResidualBlock(new BatchCost<OffsetCost<true>>(std::move(*views)), nullptr, x.data());
  } else {
    problem.AddResidualBlock(new BatchCost<OffsetCost<false>>(WithoutKl(*views)), nullptr,
                             x.data());
  }
  return Solve(problem, x, options, reason);
}

std::optional<std::vector<double>> OffsetResiduals(const Track& track, const Ellipsoid& e,
                                                   bool with_kl, const EstimatorOptions& options,
                                                   std::string* reason) {
  const Params x = ToParams(e);
  std::optional<std::vector<OffsetCost<true>>> views = OffsetViews(track, with_kl, options, reason);
  if (!views) return std::nullopt;
  std::unique_ptr<ceres::CostFunction> cost;
  if (with_kl) {
    cost = std::make_unique<BatchCost<OffsetCost<true>>>(std::move(*views));
  } else {
    cost = std::make_unique<BatchCost<OffsetCost<false>>>(WithoutKl(*views));
  }
  std::vector<double> r(cost->num_residuals());
  const double* params[] = {x.data()};
  if (!cost->Evaluate(params, r.data(), nullptr)) {
    *reason = "the ellipsoid does not project to an ellipse in every view";
    return std::nullopt;
  }
  return r;
}

std::optional<Ellipsoid> RefineBoxes(const Track& track, const Ellipsoid& init,
                                     const EstimatorOptions& options, std::string* reason) {
  Params x = ToParams(init);
  std::vector<BoxCost> views;
  for (const Observation& o : track.views) {
    BoxCost v;
    v.P = RowMajorP(o.camera);
    const Eigen::Vector4d edges = BoxEdges(o.bbox);
    v.det = {edges(0), edges(1), edges(2), edges(3)};
    // Pixel centres at integers: the image spans [-0.5, W - 0.5].
    v.clip = track.width > 0 && track.height > 0;
    v.lo[0] = v.lo[1] = -0.5;
    v.hi[0] = track.width - 0.5;
    v.hi[1] = track.height - 0.5;
    views.push_back(v);
  }
  ceres::Problem problem;
  problem.AddResidualBlock(new BatchCost<BoxCost>(std::move(views)), nullptr, x.data());
  return Solve(problem, x, options, reason);
}

}  // namespace occ::internal
