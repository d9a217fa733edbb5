#include "geometry/mvee2d.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "util/error.h"

namespace occ {
namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

}  // namespace

std::vector<int> ConvexHull2d(const std::vector<Eigen::Vector2d>& points) {
  std::vector<int> idx(points.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](int i, int j) {
    const auto &p = points[i], &q = points[j];
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  });
  idx.erase(
      std::unique(idx.begin(), idx.end(), [&](int i, int j) { return points[i] == points[j]; }),
      idx.end());
  if (idx.size() < 3) return idx;
  std::vector<int> hull(2 * idx.size());
  size_t k = 0;
  for (size_t i = 0; i < idx.size(); ++i) {  // lower chain
    while (k >= 2 && Cross(points[hull[k - 2]], points[hull[k - 1]], points[idx[i]]) <= 0) --k;
    hull[k++] = idx[i];
  }
  for (size_t i = idx.size() - 1, t = k + 1; i > 0; --i) {  // upper chain
    while (k >= t && Cross(points[hull[k - 2]], points[hull[k - 1]], points[idx[i - 1]]) <= 0) --k;
    hull[k++] = idx[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

Mvee2dResult ComputeMvee2d(const std::vector<Eigen::Vector2d>& points,
                           const Mvee2dOptions& options) {
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite()) throw BadInput("", "points", "non-finite coordinate");
  }
  if (!(options.area_tol > 0 && options.area_tol <= 1)) {
    throw BadInput("", "area_tol", "expected a value in (0, 1]");
  }
  const std::vector<int> hull = ConvexHull2d(points);
  if (hull.size() < 3) {
    throw BadInput("", "points", "fewer than 3 points off one line");
  }
  const int n = static_cast<int>(hull.size());
  // Centre and scale for conditioning.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i : hull) mean += points[i];
  mean /= n;
  double scale = 0;
  for (int i : hull) scale = std::max(scale, (points[i] - mean).norm());
  std::vector<Eigen::Vector3d> q(n);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d p = (points[hull[k]] - mean) / scale;
    q[k] = Eigen::Vector3d(p.x(), p.y(), 1);
  }
  // Khachiyan (d = 2, lifted dimension 3) with Todd-Yildirim away steps,
  // from the extreme points in u and v, polished every few steps by Newton's
  // method on the support (as geometry/mvee.cc): WA-TY alone needs tens of
  // thousands of steps on the near-cocircular hulls of pixel masks.
  // Area gap <= (1 + eps)^(3/2) - 1 roughly; eps = area_tol / 2 suffices.
  const double dim = 3, eps = options.area_tol / 2;
  std::vector<double> u(n, 0.0), omega(n);
  {
    int ext[4] = {0, 0, 0, 0};
    for (int k = 1; k < n; ++k) {
      if (q[k].x() < q[ext[0]].x()) ext[0] = k;
      if (q[k].x() > q[ext[1]].x()) ext[1] = k;
      if (q[k].y() < q[ext[2]].y()) ext[2] = k;
      if (q[k].y() > q[ext[3]].y()) ext[3] = k;
    }
    for (int k : ext) u[k] = 1;
    int distinct = 0;
    for (double w : u) distinct += w > 0;
    if (distinct < 3) {  // hull vertices are never collinear: take them all
      std::fill(u.begin(), u.end(), 1.0);
      distinct = n;
    }
    for (double& w : u) w /= distinct;
  }
  auto refresh = [&](Eigen::Matrix3d* Xi) {
    Eigen::Matrix3d X = Eigen::Matrix3d::Zero();
    for (int k = 0; k < n; ++k)
      if (u[k] > 0) X += u[k] * q[k] * q[k].transpose();
    *Xi = X.inverse();
    for (int k = 0; k < n; ++k) omega[k] = q[k].dot(*Xi * q[k]);
  };
  // Newton on max log det X(u) over the simplex face of the support.
  auto polish = [&]() {
    for (int it = 0; it < 12; ++it) {
      std::vector<int> S;
      for (int k = 0; k < n; ++k)
        if (u[k] > 0) S.push_back(k);
      const int m = static_cast<int>(S.size());
      Eigen::Matrix<double, 3, Eigen::Dynamic> Q(3, m);
      Eigen::VectorXd w(m);
      for (int a = 0; a < m; ++a) Q.col(a) = q[S[a]], w(a) = u[S[a]];
      const Eigen::Matrix3d X = Q * w.asDiagonal() * Q.transpose();
      const Eigen::MatrixXd K = Q.transpose() * X.inverse() * Q;
      const Eigen::VectorXd g = K.diagonal();
      if ((g.array() - dim).abs().maxCoeff() < 1e-13) break;
      const Eigen::MatrixXd P = K.cwiseAbs2();
      Eigen::MatrixXd Pr = P;
      Pr.diagonal().array() += 1e-13 * P.diagonal().maxCoeff();
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(Pr);
      const Eigen::VectorXd a = ldlt.solve(g);
      const Eigen::VectorXd b = ldlt.solve(Eigen::VectorXd::Ones(m));
      const Eigen::VectorXd d = a - (a.sum() / b.sum()) * b;
      const double dec2 = d.dot(P * d);
      if (!(dec2 >= 0) || !d.allFinite()) break;
      double t = dec2 > 1.0 / 16 ? 1 / (1 + std::sqrt(dec2)) : 1.0;
      int block = -1;
      for (int c = 0; c < m; ++c) {
        if (d(c) < 0 && w(c) + t * d(c) <= 0) t = w(c) / -d(c), block = c;
      }
      w += t * d;
      if (block >= 0) w(block) = 0;
      for (int c = 0; c < m; ++c) u[S[c]] = w(c) > 0 ? w(c) : 0;
      if (dec2 < 1e-26 && block < 0) break;
    }
    double total = 0;
    for (double x : u) total += x;
    for (double& x : u) x /= total;
  };
  Mvee2dResult out;
  out.hull_vertices = n;
  Eigen::Matrix3d Xi;
  refresh(&Xi);
  for (int since_polish = 0;; ++out.iterations) {
    int jmax = 0, jmin = -1;
    for (int k = 0; k < n; ++k) {
      if (omega[k] > omega[jmax]) jmax = k;
      if (u[k] > 0 && (jmin < 0 || omega[k] < omega[jmin])) jmin = k;
    }
    if (omega[jmax] <= dim * (1 + eps)) break;
    if (out.iterations >= options.max_iterations) {
      throw Failure("2D MVEE did not converge in " + std::to_string(options.max_iterations) +
                    " iterations");
    }
    int j = jmax;
    double tau = (omega[jmax] - dim) / (dim * (omega[jmax] - 1));
    if (dim - omega[jmin] > omega[jmax] - dim && u[jmin] < 1) {
      j = jmin;  // away step: shrink the weight of an inner support point
      tau = std::max((omega[jmin] - dim) / (dim * (omega[jmin] - 1)), -u[jmin] / (1 - u[jmin]));
    }
    for (double& w : u) w *= 1 - tau;
    u[j] += tau;
    if (u[j] < 1e-300) u[j] = 0;
    if (++since_polish >= 16) {
      polish();
      since_polish = 0;
    }
    refresh(&Xi);
  }
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) c += u[k] * q[k].head<2>();
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d d = q[k].head<2>() - c;
    S += u[k] * d * d.transpose();
  }
  S *= 2 * scale * scale;  // shape matrix in pixels: (x-c)^T S^-1 (x-c) <= 1
  c = mean + scale * c;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
  const Eigen::Vector2d major = es.eigenvectors().col(1);
  Ellipse e{c.x(), c.y(), std::sqrt(es.eigenvalues()[1]), std::sqrt(es.eigenvalues()[0]),
            std::atan2(major.y(), major.x())};
  e = Canonical(e);
  // Enclose every point, checked in the returned representation.
  for (int pass = 0; pass < 4; ++pass) {
    double worst = -1;
    for (int i : hull) worst = std::max(worst, ImplicitValue(e, points[i]));
    if (worst <= 0) break;
    const double f = std::sqrt(1 + worst) * (1 + 1e-12 * (1 << pass));
    e.a *= f;
    e.b *= f;
  }
  out.ellipse = e;
  return out;
}

}  // namespace occ
