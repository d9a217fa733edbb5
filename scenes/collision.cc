#include "scenes/collision.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace occ {
namespace {

// F(l) of the header, l in [0, 1].
double DualValue(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B, const Eigen::Vector3d& d,
                 double l) {
  const Eigen::Matrix3d M = (1 - l) * A + l * B;
  const Eigen::LLT<Eigen::Matrix3d> llt(M);
  if (llt.info() != Eigen::Success) return 0;  // a lower bound all the same
  return l * (1 - l) * d.dot(llt.solve(d));
}

// max F over [0, 1] by golden-section search (F is concave); stops early
// once a value above `stop_above` is seen (a certificate of separation).
double MaxDual(const Ellipsoid& a, const Ellipsoid& b, double stop_above) {
  const Eigen::Matrix3d A = a.ShapeMatrix(), B = b.ShapeMatrix();
  const Eigen::Vector3d d = b.center - a.center;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double lo = 0, hi = 1;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = DualValue(A, B, d, x1), f2 = DualValue(A, B, d, x2);
  double best = std::max(f1, f2);
  for (int it = 0; it < 200 && hi - lo > 1e-13 && best <= stop_above; ++it) {
    if (f1 < f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = DualValue(A, B, d, x2);
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = DualValue(A, B, d, x1);
    }
    best = std::max({best, f1, f2});
  }
  return best;
}

// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision
// Detection, 5.1.5).
Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) return a;  // degenerate: a sliver
  return a + ab * (vb / denom) + ac * (vc / denom);
}

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Whether some edge normal of `a` separates b from a by at least gap. For a
// convex polygon the edge's own vertex is extreme along its normal, so the
// scan over b stops at the first point too close; an axis that passes is
// then confirmed against all of a.
bool EdgeAxisSeparates(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                       double gap) {
  const size_t n = a.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = a[(i + 1) % n] - a[i];
    const double len = e.norm();
    if (!(len > 0)) continue;
    const Eigen::Vector2d out(e.y() / len, -e.x() / len);  // CCW: outward
    const double edge = out.dot(a[i]);
    bool ok = true;
    for (const Eigen::Vector2d& p : b) {
      if (out.dot(p) - edge < gap) {
        ok = false;
        break;
      }
    }
    if (!ok) continue;
    double max_a = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& p : a) max_a = std::max(max_a, out.dot(p));
    double min_b = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& p : b) min_b = std::min(min_b, out.dot(p));
    if (min_b - max_a >= gap) return true;
  }
  return false;
}

}  // namespace

double EllipsoidSeparation(const Ellipsoid& a, const Ellipsoid& b) {
  return std::sqrt(std::max(0.0, MaxDual(a, b, std::numeric_limits<double>::infinity())));
}

bool EllipsoidsOverlap(const Ellipsoid& a, const Ellipsoid& b, double margin) {
  const double grow = 1 + margin;
  const double dist = (b.center - a.center).norm();
  if (dist > grow * (a.axes.maxCoeff() + b.axes.maxCoeff()) * (1 + 1e-12)) return false;
  if (dist < grow * (a.axes.minCoeff() + b.axes.minCoeff())) return true;
  const double threshold = grow * grow * (1 + 1e-12);
  return !(MaxDual(a, b, threshold) > threshold);
}

bool TriangleMeetsEllipsoid(const Ellipsoid& e, const Eigen::Vector3d& p0,
                            const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  const Eigen::Matrix3d to_unit = e.axes.cwiseInverse().asDiagonal() * e.R.transpose();
  const Eigen::Vector3d a = to_unit * (p0 - e.center);
  const Eigen::Vector3d b = to_unit * (p1 - e.center);
  const Eigen::Vector3d c = to_unit * (p2 - e.center);
  return ClosestOnTriangle(Eigen::Vector3d::Zero(), a, b, c).squaredNorm() <= 1 + 1e-12;
}

std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {  // upper chain
    while (k >= t && Cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

bool PolygonsSeparated(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                       double gap) {
  return EdgeAxisSeparates(a, b, gap) || EdgeAxisSeparates(b, a, gap);
}

}  // namespace occ
