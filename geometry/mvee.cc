// MVEE: input checks, Kumar-Yildirim core set, WA-TY (Khachiyan with
// Todd-Yildirim away steps) interleaved with Newton steps on the support, on
// a working set that grows by the points left out (column generation),
// conversion, rescale.
//
// Lifted form: q_i = (y_i, 1), y_i the points in the core set's frame,
// M(u) = sum u_i q_i q_i^T, omega_i = q_i^T M^-1 q_i = 1 + (y_i - c)^T S^-1
// (y_i - c) with c, S the weighted mean and covariance; det M = det S.
// Certificate (Khachiyan; Todd 2016): for every u, vol(MVEE) >= V3 3^(3/2)
// sqrt(det S(u)), and (y - c)^T S^-1 (y - c) <= max omega - 1 holds every
// point, so the gap is at most ((max omega - 1) / 3)^(3/2) - 1. The weights
// live on the working set, but the stop is checked on every point (a pass of
// ten multiplications each), so the certificate is that of the whole set.
// The reported gap is that of the returned (rescaled) ellipsoid against the
// dual bound.
//
// Why a working set and no convex hull: only a handful of points (at most 9
// in 3D, generically) carry weight at the optimum. The hull (CGAL's, exact
// predicates) cost 90 % of the time and more on meshes with many coplanar
// vertices (the procedural cup and fruit: 1 to 2 ms for 700 to 1500 points);
// the working set of the bundled models is 40 to 70 points.
//
// The algorithm is affine invariant; the core set's frame makes the points
// round to within a factor that depends on d alone, so thin objects stay well
// conditioned. Fixed iteration order, ties to the lowest index: deterministic.
#include "geometry/mvee.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "geometry/internal/point_set.h"
#include "util/error.h"

namespace occ {
namespace {

constexpr double kLiftDim = 4;      // d + 1
constexpr int kRefreshEvery = 256;  // rebuild M^-1 and omega from u
constexpr int kNewtonEvery = 16;    // WA-TY steps between Newton polishes
constexpr int kNewtonSteps = 12;    // Newton steps per polish, at most
constexpr int kMaxNewtonSupport = 64;
constexpr double kRescaleMargin = 1e-12;
constexpr int kAddPerRound = 16;  // points joining the working set per pass, at most
// The working set is solved to this fraction of the tolerance (at least
// kMinInnerGap): once its support is found, Newton steps make that cheap,
// and the result then depends little on the tolerance asked for.
constexpr double kInnerFraction = 1e-3;
constexpr double kMinInnerGap = 1e-12;

// Kumar-Yildirim core set: for three mutually orthogonal directions (each
// orthogonal to the previous extreme-pair differences), the two extreme
// points. The differences, d_k = B R e_k (Gram-Schmidt), also give the
// affine frame in which we run: p = origin + B R y / 2.
struct CoreSet {
  std::vector<int> indices;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();  // orthonormal
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();  // upper triangular

  Eigen::Matrix3d Frame() const { return 0.5 * B * R; }
  Eigen::Vector3d ToFrame(const Eigen::Vector3d& p) const {
    return 2 * R.triangularView<Eigen::Upper>().solve(B.transpose() * (p - origin));
  }
};

CoreSet KumarYildirim(const std::vector<Eigen::Vector3d>& p) {
  CoreSet core;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d b;
    if (k == 0) {
      b = Eigen::Vector3d::UnitX();
    } else if (k == 1) {
      int axis;
      core.B.col(0).cwiseAbs().minCoeff(&axis);
      b = Eigen::Vector3d::Unit(axis);
      b = (b - b.dot(core.B.col(0)) * core.B.col(0)).normalized();
    } else {
      b = core.B.col(0).cross(core.B.col(1)).normalized();
    }
    int hi = 0, lo = 0;
    double hi_v = b.dot(p[0]), lo_v = hi_v;
    for (int i = 1; i < static_cast<int>(p.size()); ++i) {
      const double v = b.dot(p[i]);
      if (v > hi_v) hi_v = v, hi = i;
      if (v < lo_v) lo_v = v, lo = i;
    }
    Eigen::Vector3d diff = p[hi] - p[lo];
    for (int pass = 0; pass < 2; ++pass) {  // Gram-Schmidt, twice
      for (int m = 0; m < k; ++m) {
        const double c = diff.dot(core.B.col(m));
        core.R(m, k) += c;
        diff -= c * core.B.col(m);
      }
    }
    core.R(k, k) = diff.norm();
    if (!(core.R(k, k) > 0)) throw Failure("MVEE: flat core set");
    core.B.col(k) = diff / core.R(k, k);
    for (int i : {hi, lo}) {
      if (std::find(core.indices.begin(), core.indices.end(), i) == core.indices.end()) {
        core.indices.push_back(i);
      }
    }
  }
  for (int i : core.indices) core.origin += p[i];
  core.origin /= static_cast<double>(core.indices.size());
  return core;
}

// WA-TY and Newton on a working set of the framed points (structure of
// arrays), which grows by Add(): the points of the set are indexed 0, 1, ...
// in the order they were added.
class Khachiyan {
 public:
  int size() const { return n_; }
  const Eigen::Matrix4d& Minv() const { return minv_; }

  // Appends a point with weight 0 (call Refresh() before Run()).
  void Add(const Eigen::Vector3d& y) {
    x_.push_back(y.x());
    y_.push_back(y.y());
    z_.push_back(y.z());
    omega_.push_back(0);
    u_.push_back(0);
    in_support_.push_back(0);
    ++n_;
  }

  void Start(const std::vector<int>& core) {
    for (int i : core) {
      u_[i] = 1.0 / core.size();
      in_support_[i] = 1;
      support_.push_back(i);
    }
    Refresh();
  }

  // Runs until max omega <= omega_stop, as computed right after a Newton
  // polish (so the weights are optimal on their support, and the values
  // fresh); returns false when out of iterations.
  bool Run(double omega_stop, int max_iterations, int* iterations) {
    int since_refresh = 0;
    bool polished = false;
    while (true) {
      const int j = argmax_;
      if (omega_[j] <= omega_stop) {
        if (polished) return true;
        *iterations += Polish();
        polished = true;
        since_refresh = since_newton_ = 0;
        continue;
      }
      if (*iterations >= max_iterations) return false;
      Step(j);
      ++*iterations;
      polished = false;
      if (++since_newton_ >= kNewtonEvery) {
        *iterations += Polish();
        polished = true;
        since_refresh = since_newton_ = 0;
      } else if (++since_refresh >= kRefreshEvery) {
        Refresh();
        since_refresh = 0;
      }
    }
  }

  // Mean and covariance of the weighted points (support only).
  void Moments(Eigen::Vector3d* c, Eigen::Matrix3d* s) const {
    *c = Eigen::Vector3d::Zero();
    double total = 0;
    for (int i : support_) *c += u_[i] * Point(i), total += u_[i];
    *c /= total;
    *s = Eigen::Matrix3d::Zero();
    for (int i : support_) {
      const Eigen::Vector3d v = Point(i) - *c;
      *s += (u_[i] / total) * v * v.transpose();
    }
  }

  Eigen::Vector3d Point(int i) const { return {x_[i], y_[i], z_[i]}; }
  Eigen::Vector4d Lifted(int i) const { return {x_[i], y_[i], z_[i], 1.0}; }

  // Rebuilds M^-1 from u and every omega from M^-1.
  void Refresh() {
    double total = 0;
    for (int i : support_) total += u_[i];
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    for (int i : support_) {
      u_[i] /= total;
      const Eigen::Vector4d q = Lifted(i);
      m.noalias() += u_[i] * q * q.transpose();
    }
    minv_ = m.llt().solve(Eigen::Matrix4d::Identity());
    const Eigen::Matrix4d& a = minv_;
    double best = -1;
    for (int i = 0; i < n_; ++i) {
      const double x = x_[i], y = y_[i], z = z_[i];
      const double w = a(0, 0) * x * x + a(1, 1) * y * y + a(2, 2) * z * z + a(3, 3) +
                       2 * (a(0, 1) * x * y + a(0, 2) * x * z + a(1, 2) * y * z + a(0, 3) * x +
                            a(1, 3) * y + a(2, 3) * z);
      omega_[i] = w;
      if (w > best) best = w, argmax_ = i;
    }
    if (!std::isfinite(best)) throw Failure("MVEE: singular moment matrix");
  }

 private:
  // Newton's method for max log det M(u) on the face of the simplex spanned
  // by the support (an active set: a point whose weight reaches zero
  // leaves). Gradient omega_S, Hessian -(K o K) with K = Q_S^T M^-1 Q_S;
  // -log det M(u) is self-concordant, so the damped step 1 / (1 + decrement)
  // keeps M positive definite. Hessians of rank < |S| (more than 10 support
  // points) get a tiny ridge; WA-TY alone handles supports above
  // kMaxNewtonSupport.
  int Polish() {
    int it = 0;
    for (; it < kNewtonSteps; ++it) {
      const int m = static_cast<int>(support_.size());
      if (m > kMaxNewtonSupport) break;
      Eigen::Matrix<double, 4, Eigen::Dynamic> q(4, m);
      Eigen::VectorXd u(m);
      for (int a = 0; a < m; ++a) q.col(a) = Lifted(support_[a]), u(a) = u_[support_[a]];
      const Eigen::Matrix4d mm = q * u.asDiagonal() * q.transpose();
      const Eigen::MatrixXd k = q.transpose() * mm.llt().solve(Eigen::Matrix4d::Identity()) * q;
      const Eigen::VectorXd g = k.diagonal();
      if ((g.array() - kLiftDim).abs().maxCoeff() < 1e-13) break;
      const Eigen::MatrixXd p = k.cwiseAbs2();
      Eigen::MatrixXd pr = p;
      pr.diagonal().array() += 1e-13 * p.diagonal().maxCoeff();
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(pr);
      const Eigen::VectorXd a = ldlt.solve(g);
      const Eigen::VectorXd b = ldlt.solve(Eigen::VectorXd::Ones(m));
      const Eigen::VectorXd d = a - (a.sum() / b.sum()) * b;
      const double dec2 = d.dot(p * d);
      if (!(dec2 >= 0) || !d.allFinite()) break;
      double t = dec2 > 1.0 / 16 ? 1 / (1 + std::sqrt(dec2)) : 1.0;
      int block = -1;
      for (int c = 0; c < m; ++c) {
        if (d(c) < 0 && u(c) + t * d(c) <= 0) t = u(c) / -d(c), block = c;
      }
      u += t * d;
      if (block >= 0) u(block) = 0;
      std::vector<int> kept;
      for (int c = 0; c < m; ++c) {
        const int i = support_[c];
        u_[i] = u(c) > 0 ? u(c) : 0;
        if (u_[i] > 0)
          kept.push_back(i);
        else
          in_support_[i] = 0;
      }
      support_.swap(kept);
      if (dec2 < 1e-26 && block < 0) break;
    }
    Refresh();
    return it;
  }

  // One WA-TY step: towards the worst point j or away from the support
  // point with the smallest omega, whichever promises more.
  void Step(int j) {
    int k = support_[0];
    for (int i : support_) {
      if (omega_[i] < omega_[k] || (omega_[i] == omega_[k] && i < k)) k = i;
    }
    const double eps_plus = omega_[j] / kLiftDim - 1;
    const double eps_minus = 1 - omega_[k] / kLiftDim;
    int idx = j;
    bool drop = false;
    double beta = (omega_[j] - kLiftDim) / (kLiftDim * (omega_[j] - 1));
    if (eps_minus > eps_plus && support_.size() > 4) {
      const double w = omega_[k];
      const double drop_beta = -u_[k] / (1 - u_[k]);
      double away = w > 1 ? (w - kLiftDim) / (kLiftDim * (w - 1)) : drop_beta;
      if (away <= drop_beta) away = drop_beta, drop = true;
      // A drop that would make M singular is never optimal; skip it if
      // rounding says otherwise.
      if (1 + away * (w - 1) > 1e-10)
        idx = k, beta = away;
      else
        drop = false;
    }
    const Eigen::Vector4d g = minv_ * Lifted(idx);
    const double w = omega_[idx];
    const double s = 1 / (1 - beta);
    const double kc = beta / (1 - beta + beta * w);
    minv_ = s * (minv_ - kc * g * g.transpose());
    const double g0 = g(0), g1 = g(1), g2 = g(2), g3 = g(3);
    double best = -1;
    int arg = 0;
    for (int i = 0; i < n_; ++i) {
      const double t = x_[i] * g0 + y_[i] * g1 + z_[i] * g2 + g3;
      const double v = s * (omega_[i] - kc * t * t);
      omega_[i] = v;
      if (v > best) best = v, arg = i;
    }
    argmax_ = arg;
    for (int i : support_) u_[i] *= 1 - beta;
    if (drop) {
      u_[idx] = 0;
      in_support_[idx] = 0;
      support_.erase(std::find(support_.begin(), support_.end(), idx));
    } else {
      u_[idx] += beta;
      if (!in_support_[idx]) {
        in_support_[idx] = 1;
        support_.insert(std::lower_bound(support_.begin(), support_.end(), idx), idx);
      }
    }
  }

  int n_ = 0;
  std::vector<double> x_, y_, z_, omega_, u_;
  std::vector<char> in_support_;
  std::vector<int> support_;  // ascending
  Eigen::Matrix4d minv_;
  int argmax_ = 0;
  int since_newton_ = 0;
};

// Every input point in the core set's frame, and which of them the solver's
// working set holds. Run() alternates between the solver on its working set
// and a pass over every point: the points that the working set's ellipsoid
// leaves out (omega above the stop) join the set, the worst first, at most
// kAddPerRound at a time; it stops when none is left out, so that the
// certificate holds for every point.
class WorkingSet {
 public:
  WorkingSet(const std::vector<Eigen::Vector3d>& points, const CoreSet& core)
      : n_(static_cast<int>(points.size())), x_(n_), y_(n_), z_(n_), in_set_(n_, 0) {
    for (int i = 0; i < n_; ++i) {
      const Eigen::Vector3d v = core.ToFrame(points[i]);
      x_[i] = v.x(), y_[i] = v.y(), z_[i] = v.z();
    }
  }

  void Add(int i, Khachiyan* solver) {
    in_set_[i] = 1;
    solver->Add({x_[i], y_[i], z_[i]});
  }

  bool Run(double omega_stop, int max_iterations, Khachiyan* solver, int* iterations) {
    std::vector<std::pair<double, int>> out;
    while (true) {
      if (!solver->Run(omega_stop, max_iterations, iterations)) return false;
      const Eigen::Matrix4d& a = solver->Minv();
      const double a00 = a(0, 0), a11 = a(1, 1), a22 = a(2, 2), a33 = a(3, 3);
      const double a01 = 2 * a(0, 1), a02 = 2 * a(0, 2), a12 = 2 * a(1, 2);
      const double a03 = 2 * a(0, 3), a13 = 2 * a(1, 3), a23 = 2 * a(2, 3);
      out.clear();
      for (int i = 0; i < n_; ++i) {
        const double x = x_[i], y = y_[i], z = z_[i];
        const double w = a00 * x * x + a11 * y * y + a22 * z * z + a33 +
                         (a01 * x * y + a02 * x * z + a12 * y * z + a03 * x + a13 * y + a23 * z);
        if (w > omega_stop && !in_set_[i]) out.emplace_back(-w, i);
      }
      if (out.empty()) return true;
      const int k = std::min<int>(out.size(), kAddPerRound);
      std::partial_sort(out.begin(), out.begin() + k, out.end());
      for (int j = 0; j < k; ++j) Add(out[j].second, solver);
      solver->Refresh();
    }
  }

 private:
  int n_;
  std::vector<double> x_, y_, z_;
  std::vector<char> in_set_;
};

double MaxNormalisedRadiusSquared(const Ellipsoid& e, const std::vector<Eigen::Vector3d>& points) {
  double m = 0;
  for (const Eigen::Vector3d& p : points) {
    m = std::max(m, NormalisedRadiusSquared(e, p));
  }
  return m;
}

// The ellipsoid with shape matrix F F^T, given |det F|. The two large axes
// and their directions come from the eigenvectors of F F^T; the smallest
// axis from |det F| / (a b), the third direction as the cross product, since
// the smallest eigenvalue of F F^T loses its relative accuracy for thin
// objects (it is the square of the axis).
Ellipsoid ShapeFromFactor(const Eigen::Vector3d& center, const Eigen::Matrix3d& factor,
                          double abs_det) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(factor * factor.transpose());
  const Eigen::Vector3d l = eig.eigenvalues();  // ascending
  Ellipsoid e;
  e.center = center;
  e.R.col(0) = eig.eigenvectors().col(2);
  e.R.col(1) = eig.eigenvectors().col(1);
  e.R.col(2) = e.R.col(0).cross(e.R.col(1));
  e.axes << std::sqrt(l(2)), std::sqrt(l(1)), abs_det / std::sqrt(l(2) * l(1));
  if (eig.info() != Eigen::Success || !e.center.allFinite() || !e.R.allFinite() ||
      !e.axes.allFinite() || !(e.axes(2) > 0)) {
    throw Failure("MVEE: degenerate shape matrix");
  }
  return Canonical(e);
}

}  // namespace

MveeResult ComputeMvee(const std::vector<Eigen::Vector3d>& points, const MveeOptions& options) {
  if (!(options.volume_tol >= 1e-12 && options.volume_tol <= 1)) {
    throw BadInput("", "volume_tol",
                   "expected a relative volume tolerance in [1e-12, 1], got " +
                       std::to_string(options.volume_tol));
  }
  if (options.max_iterations < 0) {
    throw BadInput("", "max_iterations", "expected a count >= 0");
  }
  internal::CheckSpansThreeDimensions(points);
  MveeResult result;

  // Run in the core set's frame (the algorithm is affine invariant), so that
  // thin objects stay well conditioned.
  const CoreSet core = KumarYildirim(points);
  const Eigen::Matrix3d L = core.Frame();
  WorkingSet all(points, core);
  Khachiyan solver;
  for (int i : core.indices) all.Add(i, &solver);
  {
    std::vector<int> start(solver.size());
    for (int k = 0; k < solver.size(); ++k) start[k] = k;
    solver.Start(start);
  }
  // |det L| from the triangular factor (B is orthonormal), accurate when thin.
  const double log_det_l = (0.5 * core.R.diagonal()).array().abs().log().sum();
  // Stop at half the tolerance: the rest is headroom for the rescale.
  for (double target = 0.5 * options.volume_tol;; target *= 0.25) {
    const double inner = std::max(kInnerFraction * target, kMinInnerGap);
    const double omega_stop = 1 + 3 * std::pow(1 + inner, 2.0 / 3.0);
    if (!all.Run(omega_stop, options.max_iterations, &solver, &result.iterations)) {
      throw Failure("MVEE did not reach volume_tol " + std::to_string(options.volume_tol) + " in " +
                    std::to_string(options.max_iterations) + " iterations");
    }
    Eigen::Vector3d c;
    Eigen::Matrix3d s;
    solver.Moments(&c, &s);
    // Shape L (3 S) L^T = F F^T with F = L C, C the Cholesky factor of 3 S;
    // L = B R / 2 with B orthonormal, R and C triangular.
    const Eigen::Matrix3d chol = (3 * s).llt().matrixL();
    const double log_det_f = log_det_l + chol.diagonal().array().log().sum();
    Ellipsoid e = ShapeFromFactor(core.origin + L * c, L * chol, std::exp(log_det_f));
    // Rescale about the centre so that every input point is inside, checked
    // in the returned representation (tight: shrinks as well as grows).
    double m = MaxNormalisedRadiusSquared(e, points);
    for (int tries = 0; m > 1 || tries == 0; ++tries) {
      if (tries == 4 || !(m > 0) || !std::isfinite(m)) {
        throw Failure("MVEE: could not rescale to contain every point");
      }
      e.axes *= std::sqrt(m) * (1 + kRescaleMargin);
      m = MaxNormalisedRadiusSquared(e, points);
    }
    // Certified gap against the dual bound, which is the volume of the
    // ellipsoid before the rescale: V3 |det F| = V3 3^(3/2) sqrt(det S_world).
    result.volume_gap = std::expm1(std::log(e.axes.prod()) - log_det_f);
    result.ellipsoid = e;
    if (result.volume_gap <= options.volume_tol || target < 1e-14) break;
  }
  result.working_set = solver.size();
  return result;
}

}  // namespace occ
