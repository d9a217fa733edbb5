// Minimum-volume enclosing ellipsoid (MVEE) of a 3D point set.
//
// Method: the convex hull first (CGAL; only hull vertices can be support
// points), then Khachiyan's algorithm with Todd-Yildirim away steps from a
// Kumar-Yildirim initial core set, run to a tolerance far below the volume
// target. Finally the ellipsoid is rescaled about its centre so that every
// input point lies inside it, checked in the returned representation.
//
// Guarantees: every input point p satisfies NormalisedRadiusSquared(e, p) <= 1;
// the volume is within options.volume_tol (relative) of the true minimum.
// Degenerate input (fewer than 4 distinct points, all points coplanar or
// collinear, non-finite coordinates) throws occ::Error (kBadInput, field
// "vertices"), never returns a NaN ellipsoid.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/ellipsoid.h"

namespace occ {

struct MveeOptions {
  // Relative volume gap to the minimum that the result must be within.
  double volume_tol = 1e-5;
  int max_iterations = 100000;
};

struct MveeResult {
  Ellipsoid ellipsoid;  // canonical
  int hull_vertices = 0;
  int iterations = 0;
  // Certified upper bound on volume / min_volume - 1 at convergence.
  double volume_gap = 0;
};

MveeResult ComputeMvee(const std::vector<Eigen::Vector3d>& points,
                       const MveeOptions& options = {});

// Indices of the convex hull's vertices (CGAL), sorted ascending. Throws
// occ::Error (kBadInput) for fewer than 4 distinct or coplanar points.
std::vector<int> ConvexHullVertices(const std::vector<Eigen::Vector3d>& points);

}  // namespace occ
