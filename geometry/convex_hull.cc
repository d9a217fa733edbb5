// Convex hull vertices with CGAL (exact predicates, inexact constructions),
// and the input checks that the MVEE shares (internal/point_set.h). The only
// file in geometry/ that includes CGAL headers.
//
// Degeneracy is decided in two steps, both before any hull is built:
// exactly (CGAL's predicates: distinct, collinear, coplanar), then relative
// to the point set's own scale (smallest against largest singular value of
// the centred points), so that points coplanar or collinear up to rounding
// are rejected too. CGAL 5.5's convex_hull_3 can loop or crash on such
// nearly degenerate input, so it never sees it.
//
// Speed: points strictly inside a small inner polytope are dropped first,
// then duplicates (CGAL's hull slows down on them), then CGAL runs.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Extreme_points_traits_adapter_3.h>
#include <CGAL/convex_hull_3.h>
#include <CGAL/property_map.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "geometry/internal/point_set.h"
#include "geometry/mvee.h"
#include "util/error.h"

namespace occ {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;

// Below this ratio of smallest to largest singular value of the centred
// points the set is flat for all practical purposes: its MVEE would have an
// axis at the level of rounding noise.
constexpr double kMinRelativeThickness = 1e-9;

// Number of distinct points, counted up to `cap` (for error messages).
int CountDistinct(const std::vector<Point3>& p, int cap) {
  std::vector<Point3> distinct;
  for (const Point3& q : p) {
    if (std::find(distinct.begin(), distinct.end(), q) == distinct.end()) {
      distinct.push_back(q);
      if (static_cast<int>(distinct.size()) >= cap) break;
    }
  }
  return static_cast<int>(distinct.size());
}

// Throws unless the points affinely span R^3 (exact predicates).
void CheckAffinelyIndependent(const std::vector<Point3>& p) {
  const size_t n = p.size();
  size_t i1 = 1;
  while (i1 < n && p[i1] == p[0]) ++i1;
  size_t i2 = i1 + 1;
  while (i2 < n && CGAL::collinear(p[0], p[i1], p[i2])) ++i2;
  size_t i3 = i2 + 1;
  while (i3 < n && CGAL::coplanar(p[0], p[i1], p[i2], p[i3])) ++i3;
  if (i3 < n) return;
  const int distinct = CountDistinct(p, 4);
  std::string what;
  if (distinct < 4) {
    what = "only " + std::to_string(distinct) + " distinct point" + (distinct == 1 ? "" : "s");
  } else if (i2 >= n) {
    what = "all points are collinear";
  } else {
    what = "all points are coplanar";
  }
  throw BadInput("", "vertices",
                 what +
                     "; an enclosing ellipsoid needs at least 4 points "
                     "that are not coplanar");
}

// R factor (Householder) of the n x 3 matrix with the given rows, n >= 3.
// Its singular values are those of the matrix, to accuracy relative to the
// largest, which the covariance (squared) would not give for thin sets.
Eigen::Matrix3d RFactor(std::vector<Eigen::Vector3d> rows) {
  const size_t n = rows.size();
  Eigen::Matrix3d r = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    double norm2 = 0;
    for (size_t i = k; i < n; ++i) norm2 += rows[i][k] * rows[i][k];
    const double head = rows[k][k];
    const double alpha = head > 0 ? -std::sqrt(norm2) : std::sqrt(norm2);
    const double v_head = head - alpha;
    const double v_norm2 = norm2 - head * head + v_head * v_head;
    r(k, k) = alpha;
    for (int j = k + 1; j < 3; ++j) {
      if (v_norm2 > 0) {
        double dot = v_head * rows[k][j];
        for (size_t i = k + 1; i < n; ++i) dot += rows[i][k] * rows[i][j];
        const double f = 2 * dot / v_norm2;
        rows[k][j] -= f * v_head;
        for (size_t i = k + 1; i < n; ++i) rows[i][j] -= f * rows[i][k];
      }
      r(k, j) = rows[k][j];
    }
  }
  return r;
}

// Smallest over largest singular value of the centred points.
double RelativeThickness(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : points) mean += x;
  mean /= static_cast<double>(points.size());
  std::vector<Eigen::Vector3d> centred;
  centred.reserve(points.size());
  for (const Eigen::Vector3d& x : points) centred.push_back(x - mean);
  const Eigen::Vector3d sigma =
      Eigen::JacobiSVD<Eigen::Matrix3d>(RFactor(std::move(centred))).singularValues();
  return sigma(0) > 0 ? sigma(2) / sigma(0) : 0;
}

// Indices of the points that may be hull vertices: all but those strictly
// inside the hull of the extreme points in 26 directions (a polytope inside
// the hull, so what it drops is interior). Tests run in coordinates centred
// on the bounding box, and each plane's margin bounds its rounding error,
// including the direction error of the normal of a small or sliver facet,
// with a factor of about 1000 to spare: no hull vertex is ever dropped.
std::vector<std::size_t> Candidates(const std::vector<Point3>& p) {
  const size_t n = p.size();
  Eigen::Vector3d lo(p[0].x(), p[0].y(), p[0].z()), hi = lo;
  for (const Point3& q : p) {
    const Eigen::Vector3d v(q.x(), q.y(), q.z());
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3d mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  const double scale = (hi - lo).norm();
  const auto centred = [&](const Point3& q) {
    return Eigen::Vector3d(q.x() - mid.x(), q.y() - mid.y(), q.z() - mid.z());
  };
  std::vector<std::size_t> all(n);
  for (size_t i = 0; i < n; ++i) all[i] = i;
  if (!(half.minCoeff() > 0)) return all;
  std::vector<std::size_t> extreme;
  for (int a = -1; a <= 1; ++a) {
    for (int b = -1; b <= 1; ++b) {
      for (int c = -1; c <= 1; ++c) {
        if (a == 0 && b == 0 && c == 0) continue;
        const Eigen::Vector3d dir = Eigen::Vector3d(a, b, c).cwiseQuotient(half);
        size_t best = 0;
        double best_v = -HUGE_VAL;
        for (size_t i = 0; i < n; ++i) {
          const double v = dir.x() * p[i].x() + dir.y() * p[i].y() + dir.z() * p[i].z();
          if (v > best_v) best_v = v, best = i;
        }
        extreme.push_back(best);
      }
    }
  }
  std::sort(extreme.begin(), extreme.end());
  extreme.erase(std::unique(extreme.begin(), extreme.end()), extreme.end());
  std::vector<Point3> inner;
  std::vector<Eigen::Vector3d> inner_c;
  for (size_t i : extreme) inner.push_back(p[i]), inner_c.push_back(centred(p[i]));
  // A flat inner polytope would drop little, and is the kind of input on
  // which CGAL's hull misbehaves.
  if (inner.size() < 4 || !(RelativeThickness(inner_c) > 1e-4)) return all;
  std::vector<Point3> vertices;
  std::vector<std::array<std::size_t, 3>> faces;
  CGAL::convex_hull_3(inner.begin(), inner.end(), vertices, faces);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Point3& v : vertices) centre += centred(v);
  centre /= static_cast<double>(vertices.size());
  std::vector<Eigen::Vector4d> planes;  // (n, w): n . x < w is inside
  for (const auto& f : faces) {
    const Eigen::Vector3d v0 = centred(vertices[f[0]]);
    const Eigen::Vector3d e1 = centred(vertices[f[1]]) - v0;
    const Eigen::Vector3d e2 = centred(vertices[f[2]]) - v0;
    const Eigen::Vector3d cross = e1.cross(e2);
    const double area2 = cross.norm();
    if (!(area2 > 0)) return all;
    const double margin =
        scale * (1e-9 + 1e-13 * (e1.norm() * e2.norm() + scale * (e1.norm() + e2.norm())) / area2);
    Eigen::Vector3d normal = cross / area2;
    double offset = normal.dot(v0);
    const double side = normal.dot(centre) - offset;
    if (!(std::abs(side) > margin)) return all;  // no certain orientation
    if (side > 0) normal = -normal, offset = -offset;
    planes.emplace_back(normal.x(), normal.y(), normal.z(), offset - margin);
  }
  std::vector<std::size_t> kept;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = centred(p[i]);
    for (const Eigen::Vector4d& h : planes) {
      if (h.x() * q.x() + h.y() * q.y() + h.z() * q.z() >= h.w()) {
        kept.push_back(i);
        break;
      }
    }
  }
  return kept;
}

// Duplicates slow CGAL's hull down (degenerate predicates): keeps the lowest
// index of each point.
std::vector<std::size_t> Unique(const std::vector<Point3>& p, std::vector<std::size_t> idx) {
  std::sort(idx.begin(), idx.end(),
            [&](std::size_t i, std::size_t j) { return p[i] < p[j] || (p[i] == p[j] && i < j); });
  idx.erase(std::unique(idx.begin(), idx.end(),
                        [&](std::size_t i, std::size_t j) { return p[i] == p[j]; }),
            idx.end());
  return idx;
}

}  // namespace

namespace internal {

void CheckSpansThreeDimensions(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4) {
    throw BadInput("", "vertices",
                   std::to_string(points.size()) +
                       " points given; an enclosing ellipsoid needs at least "
                       "4 points that are not coplanar");
  }
  std::vector<Point3> p;
  p.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& x = points[i];
    if (!x.allFinite()) {
      throw BadInput(
          "", "vertices",
          "point " + std::to_string(i) + " has a non-finite coordinate (NaN or infinity)");
    }
    p.emplace_back(x.x(), x.y(), x.z());
  }
  CheckAffinelyIndependent(p);
  const double thickness = RelativeThickness(points);
  if (!(thickness > kMinRelativeThickness)) {
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, "%.3g", thickness);
    throw BadInput("", "vertices",
                   std::string("points are coplanar or collinear up to "
                               "rounding (relative thickness ") +
                       ratio + "); an enclosing ellipsoid needs points that span 3D");
  }
}

}  // namespace internal

std::vector<int> ConvexHullVertices(const std::vector<Eigen::Vector3d>& points) {
  internal::CheckSpansThreeDimensions(points);
  std::vector<Point3> p;
  p.reserve(points.size());
  for (const Eigen::Vector3d& x : points) p.emplace_back(x.x(), x.y(), x.z());
  const std::vector<std::size_t> indices = Unique(p, Candidates(p));
  std::vector<std::size_t> extreme;
  CGAL::extreme_points_3(indices, std::back_inserter(extreme),
                         CGAL::make_extreme_points_traits_adapter(CGAL::make_property_map(p)));

  std::vector<int> hull(extreme.begin(), extreme.end());
  std::sort(hull.begin(), hull.end());
  hull.erase(std::unique(hull.begin(), hull.end()), hull.end());
  if (hull.size() < 4) {
    throw Failure(
        "convex hull has fewer than 4 vertices for points that "
        "span 3D");
  }
  return hull;
}

}  // namespace occ
