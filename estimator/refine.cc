#include "estimator/internal/refine.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "estimator/sensor_model.h"

namespace occ::internal {
namespace {

using Params = RefineParams;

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

// dR / d aa_j (row-major) of ceres::AngleAxisToRotationMatrix at aa, R its
// value: [J_l(aa) e_j]x R with J_l the left Jacobian of SO(3),
// I + (1 - cos t) / t^2 [aa]x + (t - sin t) / t^3 [aa]x^2; for
// t^2 <= epsilon, where Ceres uses R = I + [aa]x, [e_j]x.
void RotationDerivatives(const double* aa, const double* R, double dR[3][9]) {
  const double t2 = aa[0] * aa[0] + aa[1] * aa[1] + aa[2] * aa[2];
  const auto cross_times = [](const double w[3], const double* M, double* out) {
    // [w]x M for a row-major 3x3 M.
    for (int k = 0; k < 3; ++k) {
      out[k] = w[1] * M[6 + k] - w[2] * M[3 + k];
      out[3 + k] = w[2] * M[k] - w[0] * M[6 + k];
      out[6 + k] = w[0] * M[3 + k] - w[1] * M[k];
    }
  };
  if (!(t2 > std::numeric_limits<double>::epsilon())) {
    const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (int j = 0; j < 3; ++j) {
      const double e[3] = {j == 0 ? 1.0 : 0.0, j == 1 ? 1.0 : 0.0, j == 2 ? 1.0 : 0.0};
      cross_times(e, I, dR[j]);
    }
    return;
  }
  const double t = std::sqrt(t2);
  const double f1 = (1 - std::cos(t)) / t2, f2 = (t - std::sin(t)) / (t2 * t);
  for (int j = 0; j < 3; ++j) {
    // J_l e_j = e_j + f1 aa x e_j + f2 aa x (aa x e_j).
    const double e[3] = {j == 0 ? 1.0 : 0.0, j == 1 ? 1.0 : 0.0, j == 2 ? 1.0 : 0.0};
    const double ax[3] = {aa[1] * e[2] - aa[2] * e[1], aa[2] * e[0] - aa[0] * e[2],
                          aa[0] * e[1] - aa[1] * e[0]};
    const double axx[3] = {aa[1] * ax[2] - aa[2] * ax[1], aa[2] * ax[0] - aa[0] * ax[2],
                           aa[0] * ax[1] - aa[1] * ax[0]};
    double w[3];
    for (int k = 0; k < 3; ++k) w[k] = e[k] + f1 * ax[k] + f2 * axx[k];
    cross_times(w, R, dR[j]);
  }
}

// The offset residuals of every view (OffsetCost's, bit for bit) with
// analytic derivatives: per view, the shape's 5 x 9 Jacobian
// (ProjectToShapeWithJacobian) times the residuals' 7 x 5 one (OffsetsJacobian,
// KlGradient). About three times cheaper than the Jets of BatchCost.
template <bool kWithKl>
class AnalyticOffsetCost : public ceres::CostFunction {
 public:
  static constexpr int kPerView = OffsetCost<kWithKl>::kResiduals;

  explicit AnalyticOffsetCost(std::vector<OffsetCost<kWithKl>> views) : views_(std::move(views)) {
    set_num_residuals(kPerView * static_cast<int>(views_.size()));
    mutable_parameter_block_sizes()->push_back(9);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    double R[9];
    ceres::AngleAxisToRotationMatrix(x, ceres::RowMajorAdapter3x3(R));
    const double ax2[3] = {std::exp(2 * x[6]), std::exp(2 * x[7]), std::exp(2 * x[8])};
    if (jacobians == nullptr || jacobians[0] == nullptr) {
      for (size_t v = 0; v < views_.size(); ++v) {
        if (!views_[v](R, x + 3, ax2, residuals + kPerView * v)) return false;
      }
      return true;
    }
    double dR[3][9];
    RotationDerivatives(x, R, dR);
    for (size_t v = 0; v < views_.size(); ++v) {
      const OffsetCost<kWithKl>& view = views_[v];
      double* r = residuals + kPerView * v;
      double* jac = jacobians[0] + 9 * kPerView * v;
      ConicShape<double> s;
      double js[5][9];
      if (!ProjectToShapeWithJacobian(R, dR, x + 3, ax2, view.P.data(), &s, js)) return false;
      double off[6];
      if (!ShapeToOffsets(s, view.q, off)) return false;
      double d[6][5];
      OffsetsJacobian(s, view.q, d);
      for (int k = 0; k < 6; ++k) {
        const double diff =
            k == kDtheta ? RectifiedThetaDiff(view.det[k], off[k]) : view.det[k] - off[k];
        r[k] = diff * view.inv_sigma[k];
        for (int p = 0; p < 9; ++p) {
          double sum = 0;
          for (int m = 0; m < 5; ++m) sum += d[k][m] * js[m][p];
          jac[9 * k + p] = -sum * view.inv_sigma[k];
        }
      }
      if constexpr (kWithKl) {
        r[6] = KlToDetection(s, view.gauss) * view.inv_sigma_obs;
        double g[5];
        KlGradient(s, view.gauss, g);
        for (int p = 0; p < 9; ++p) {
          double sum = 0;
          for (int m = 0; m < 5; ++m) sum += g[m] * js[m][p];
          jac[54 + p] = sum * view.inv_sigma_obs;
        }
      }
    }
    return true;
  }

 private:
  std::vector<OffsetCost<kWithKl>> views_;
};

// The same least-squares problem handed to Ceres as 10 residuals instead of
// 7 per view: with J, r the full Jacobian and residuals and A = J^T J =
// R^T R (R upper triangular, from A's Cholesky factor after scaling its
// columns to unit diagonal, as Ceres's Jacobi scaling does), the residuals
// r~ = (R^-T J^T r, sqrt(|r|^2 - |R^-T J^T r|^2)) and the Jacobian
// J~ = [R; 0] have J~^T J~ = J^T J, J~^T r~ = J^T r and |r~| = |r|: the
// Levenberg-Marquardt model, its steps and the cost are those of the full
// problem, and Ceres's own work per iteration (scaling, copying and checking
// the Jacobian, forming J^T J) shrinks from 7 x views x 9 entries to 90.
// Where A is not positive definite after scaling (views that leave a
// direction undetermined), R comes from A's eigendecomposition (J~ =
// Lambda^1/2 V^T, r~ zero along the null space, where J^T r has no part).
// Residual-only evaluations, which Ceres uses for the cost alone, return
// (0, ..., 0, |r|).
template <bool kWithKl>
class CompressedOffsetCost : public ceres::CostFunction {
 public:
  static constexpr int kRows = 10;

  explicit CompressedOffsetCost(std::vector<OffsetCost<kWithKl>> views) : full_(std::move(views)) {
    set_num_residuals(kRows);
    mutable_parameter_block_sizes()->push_back(9);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int n = full_.num_residuals();
    r_.resize(n);
    if (jacobians == nullptr || jacobians[0] == nullptr) {
      if (!full_.Evaluate(parameters, r_.data(), nullptr)) return false;
      double ss = 0;
      for (double v : r_) ss += v * v;
      for (int k = 0; k < 9; ++k) residuals[k] = 0;
      residuals[9] = std::sqrt(ss);
      return true;
    }
    j_.resize(9 * static_cast<size_t>(n));
    double* jac[] = {j_.data()};
    if (!full_.Evaluate(parameters, r_.data(), jac)) return false;
    using Mat9 = Eigen::Matrix<double, 9, 9>;
    using Vec9 = Eigen::Matrix<double, 9, 1>;
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor>> J(j_.data(),
                                                                                        n, 9);
    const Eigen::Map<const Eigen::VectorXd> r(r_.data(), n);
    Mat9 A = Mat9::Zero();
    A.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
    A.triangularView<Eigen::StrictlyUpper>() = A.transpose();
    const Vec9 b = J.transpose() * r;
    const double ss = r.squaredNorm();
    // Column scaling: D = diag(A)^-1/2 (1 for a zero column).
    Vec9 d;
    for (int k = 0; k < 9; ++k) d(k) = A(k, k) > 0 ? 1 / std::sqrt(A(k, k)) : 1.0;
    const Mat9 As = d.asDiagonal() * A * d.asDiagonal();
    const Vec9 bs = d.cwiseProduct(b);
    Mat9 Rs;  // J~ = Rs D^-1
    Vec9 rt;
    const Eigen::LLT<Mat9> llt(As);
    const double min_pivot =
        llt.info() == Eigen::Success ? Vec9(llt.matrixLLT().diagonal()).cwiseAbs().minCoeff() : 0.0;
    if (min_pivot > 1e-7) {
      Rs = llt.matrixU();
      rt = llt.matrixL().solve(bs);
    } else {
      const Eigen::SelfAdjointEigenSolver<Mat9> eig(As);
      const double top = std::max(eig.eigenvalues().maxCoeff(), 0.0);
      for (int k = 0; k < 9; ++k) {
        const double lambda = eig.eigenvalues()(k);
        const bool kept = lambda > 1e-14 * top;
        const double root = kept ? std::sqrt(lambda) : 0.0;
        Rs.row(k) = root * eig.eigenvectors().col(k).transpose();
        rt(k) = kept ? eig.eigenvectors().col(k).dot(bs) / root : 0.0;
      }
    }
    for (int k = 0; k < 9; ++k) residuals[k] = rt(k);
    residuals[9] = std::sqrt(std::max(0.0, ss - rt.squaredNorm()));
    double* out = jacobians[0];
    for (int k = 0; k < 9; ++k) {
      for (int p = 0; p < 9; ++p) out[9 * k + p] = Rs(k, p) / d(p);
    }
    for (int p = 0; p < 9; ++p) out[81 + p] = 0;
    return true;
  }

 private:
  AnalyticOffsetCost<kWithKl> full_;
  mutable std::vector<double> r_, j_;  // one problem per object, one thread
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
    problem.AddResidualBlock(new CompressedOffsetCost<true>(std::move(*views)), nullptr, x.data());
  } else {
    problem.AddResidualBlock(new CompressedOffsetCost<false>(WithoutKl(*views)), nullptr, x.data());
  }
  return Solve(problem, x, options, reason);
}

RefineParams ToRefineParams(const Ellipsoid& e) { return ToParams(e); }

bool EvaluateOffsetResiduals(const Track& track, const RefineParams& x, bool with_kl,
                             const EstimatorOptions& options, Derivatives derivatives,
                             std::vector<double>* residuals, std::vector<double>* jacobian,
                             std::string* reason) {
  std::optional<std::vector<OffsetCost<true>>> views = OffsetViews(track, with_kl, options, reason);
  if (!views) return false;
  std::unique_ptr<ceres::CostFunction> cost;
  const bool analytic = derivatives == Derivatives::kAnalytic;
  if (derivatives == Derivatives::kCompressed) {
    if (with_kl) {
      cost = std::make_unique<CompressedOffsetCost<true>>(std::move(*views));
    } else {
      cost = std::make_unique<CompressedOffsetCost<false>>(WithoutKl(*views));
    }
  } else if (with_kl && analytic) {
    cost = std::make_unique<AnalyticOffsetCost<true>>(std::move(*views));
  } else if (with_kl) {
    cost = std::make_unique<BatchCost<OffsetCost<true>>>(std::move(*views));
  } else if (analytic) {
    cost = std::make_unique<AnalyticOffsetCost<false>>(WithoutKl(*views));
  } else {
    cost = std::make_unique<BatchCost<OffsetCost<false>>>(WithoutKl(*views));
  }
  residuals->assign(cost->num_residuals(), 0.0);
  double* jac[] = {nullptr};
  if (jacobian) {
    jacobian->assign(9 * cost->num_residuals(), 0.0);
    jac[0] = jacobian->data();
  }
  const double* params[] = {x.data()};
  if (!cost->Evaluate(params, residuals->data(), jacobian ? jac : nullptr)) {
    *reason = "the ellipsoid does not project to an ellipse in every view";
    return false;
  }
  return true;
}

std::optional<std::vector<double>> OffsetResiduals(const Track& track, const Ellipsoid& e,
                                                   bool with_kl, const EstimatorOptions& options,
                                                   std::string* reason) {
  std::vector<double> r;
  if (!EvaluateOffsetResiduals(track, ToParams(e), with_kl, options, Derivatives::kAutomatic, &r,
                               nullptr, reason)) {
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
