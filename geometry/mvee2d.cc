#include "geometry/mvee2d.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "geometry/error.h"

namespace occ {
namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a,
             const Eigen::Vector2d& b) {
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
  idx.erase(std::unique(idx.begin(), idx.end(),
                        [&](int i, int j) { return points[i] == points[j]; }),
            idx.end());
  if (idx.size() < 3) return idx;
  std::vector<int> hull(2 * idx.size());
  size_t k = 0;
  for (size_t i = 0; i < idx.size(); ++i) {  // lower chain
    while (k >= 2 &&
           Cross(points[hull[k - 2]], points[hull[k - 1]], points[idx[i]]) <= 0)
      --k;
    hull[k++] = idx[i];
  }
  for (size_t i = idx.size() - 1, t = k + 1; i > 0; --i) {  // upper chain
    while (k >= t && Cross(points[hull[k - 2]], points[hull[k - 1]],
                           points[idx[i - 1]]) <= 0)
      --k;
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
  // Khachiyan (d = 2, lifted dimension 3) with Todd-Yildirim away steps.
  // Area gap <= (1 + eps)^(3/2) - 1 roughly; eps = area_tol / 2 suffices.
  const double dim = 3, eps = options.area_tol / 2;
  std::vector<double> u(n, 1.0 / n), omega(n);
  Mvee2dResult out;
  out.hull_vertices = n;
  for (;; ++out.iterations) {
    Eigen::Matrix3d X = Eigen::Matrix3d::Zero();
    for (int k = 0; k < n; ++k) X += u[k] * q[k] * q[k].transpose();
    const Eigen::Matrix3d Xi = X.inverse();
    int jmax = 0, jmin = -1;
    for (int k = 0; k < n; ++k) {
      omega[k] = q[k].dot(Xi * q[k]);
      if (omega[k] > omega[jmax]) jmax = k;
      if (u[k] > 0 && (jmin < 0 || omega[k] < omega[jmin])) jmin = k;
    }
    if (omega[jmax] <= dim * (1 + eps)) break;
    if (out.iterations >= options.max_iterations) {
      throw Failure("2D MVEE did not converge in " +
                    std::to_string(options.max_iterations) + " iterations");
    }
    int j = jmax;
    double tau = (omega[jmax] - dim) / (dim * (omega[jmax] - 1));
    if (dim - omega[jmin] > omega[jmax] - dim && u[jmin] < 1) {
      j = jmin;  // away step: shrink the weight of an inner support point
      tau = std::max((omega[jmin] - dim) / (dim * (omega[jmin] - 1)),
                     -u[jmin] / (1 - u[jmin]));
    }
    for (double& w : u) w *= 1 - tau;
    u[j] += tau;
    if (u[j] < 0) u[j] = 0;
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
  Ellipse e{c.x(), c.y(), std::sqrt(es.eigenvalues()[1]),
            std::sqrt(es.eigenvalues()[0]), std::atan2(major.y(), major.x())};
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
