// Convex hull vertices with CGAL (exact predicates, inexact constructions).
// The only file in geometry/ that includes CGAL headers.
//
// Degeneracy is decided in two steps: exactly (CGAL's predicates: distinct,
// collinear, coplanar), then relative to the point set's own scale (the
// smallest singular value of the centred hull vertices against the largest),
// so that points that are coplanar up to rounding are rejected too.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Extreme_points_traits_adapter_3.h>
#include <CGAL/convex_hull_3.h>
#include <CGAL/property_map.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "geometry/error.h"
#include "geometry/mvee.h"

namespace occ {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;

// Below this ratio of smallest to largest singular value of the centred hull
// vertices the set is flat for all practical purposes: its MVEE would have an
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
    what = "only " + std::to_string(distinct) + " distinct point" +
           (distinct == 1 ? "" : "s");
  } else if (i2 >= n) {
    what = "all points are collinear";
  } else {
    what = "all points are coplanar";
  }
  throw BadInput("", "vertices",
                 what + "; an enclosing ellipsoid needs at least 4 points "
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

// Throws if the hull vertices are flat relative to their own extent.
void CheckThickness(const std::vector<Eigen::Vector3d>& points,
                    const std::vector<int>& hull) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : hull) mean += points[i];
  mean /= static_cast<double>(hull.size());
  std::vector<Eigen::Vector3d> centred;
  centred.reserve(hull.size());
  for (int i : hull) centred.push_back(points[i] - mean);
  const Eigen::Vector3d sigma =
      Eigen::JacobiSVD<Eigen::Matrix3d>(RFactor(std::move(centred)))
          .singularValues();
  if (!(sigma(2) > kMinRelativeThickness * sigma(0))) {
    throw BadInput("", "vertices",
                   "points are coplanar or collinear up to rounding "
                   "(relative thickness " +
                       std::to_string(sigma(0) > 0 ? sigma(2) / sigma(0) : 0) +
                       "); an enclosing ellipsoid needs points that span 3D");
  }
}

}  // namespace

std::vector<int> ConvexHullVertices(const std::vector<Eigen::Vector3d>& points) {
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
      throw BadInput("", "vertices",
                     "point " + std::to_string(i) +
                         " has a non-finite coordinate (NaN or infinity)");
    }
    p.emplace_back(x.x(), x.y(), x.z());
  }
  CheckAffinelyIndependent(p);

  std::vector<std::size_t> indices(p.size());
  for (size_t i = 0; i < indices.size(); ++i) indices[i] = i;
  std::vector<std::size_t> extreme;
  CGAL::extreme_points_3(
      indices, std::back_inserter(extreme),
      CGAL::make_extreme_points_traits_adapter(CGAL::make_property_map(p)));

  std::vector<int> hull(extreme.begin(), extreme.end());
  std::sort(hull.begin(), hull.end());
  hull.erase(std::unique(hull.begin(), hull.end()), hull.end());
  if (hull.size() < 4) {
    throw Failure("convex hull has fewer than 4 vertices for points that "
                  "span 3D");
  }
  CheckThickness(points, hull);
  return hull;
}

}  // namespace occ
