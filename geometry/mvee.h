// Minimum-volume enclosing ellipsoid (MVEE) of a 3D point set.
//
// Method: Khachiyan's algorithm with Todd-Yildirim away steps (WA-TY) from a
// Kumar-Yildirim initial core set, with Newton steps on the current support
// every few iterations (active set; this is what makes it fast: tens of
// iterations instead of thousands), run on a working set of the points that
// grows by those the working set's ellipsoid leaves out, the worst first,
// until it leaves out none (no convex hull: only a handful of points carry
// weight at the optimum). It stops on Khachiyan's certificate, checked on
// every point, max_i omega_i <= (d + 1)(1 + eps) with eps set from
// volume_tol. Finally the ellipsoid is rescaled about its centre so that
// every input point lies inside it, checked in the returned representation.
//
// Guarantees: every input point p satisfies NormalisedRadiusSquared(e, p) <= 1
// (exactly, in double arithmetic); the volume is within options.volume_tol
// (relative) of the true minimum, certified by the dual bound. The result is
// deterministic (fixed iteration order, ties to the lowest index).
// Degenerate input (fewer than 4 distinct points, all points coplanar or
// collinear, exactly or up to rounding, non-finite coordinates) throws
// occ::Error (kBadInput, field "vertices"), never returns a NaN ellipsoid.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/ellipsoid.h"

namespace occ {

struct MveeOptions {
  // Relative volume gap to the minimum that the result must be within, in
  // [1e-12, 1] (else kBadInput, field "volume_tol").
  double volume_tol = 1e-5;
  // WA-TY plus Newton steps; running out throws occ::Error (kFailure).
  int max_iterations = 100000;
};

struct MveeResult {
  Ellipsoid ellipsoid;  // canonical
  int working_set = 0;  // points the iterations ran over (the rest were checked)
  int iterations = 0;   // WA-TY steps plus Newton steps
  // Certified upper bound on volume / min_volume - 1 at convergence.
  double volume_gap = 0;
};

MveeResult ComputeMvee(const std::vector<Eigen::Vector3d>& points, const MveeOptions& options = {});

// Indices of the convex hull's vertices (CGAL, exact predicates), sorted
// ascending; of duplicated points only the lowest index. Throws occ::Error
// (kBadInput, field "vertices") for non-finite coordinates, fewer than 4
// distinct points, or points that are coplanar or collinear, exactly or up to
// rounding (smallest singular value of the centred points below 1e-9 of the
// largest).
std::vector<int> ConvexHullVertices(const std::vector<Eigen::Vector3d>& points);

}  // namespace occ
