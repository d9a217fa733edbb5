// Input checks shared by the convex hull and the MVEE (private to geometry/).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace occ::internal {

// Throws occ::Error (kBadInput, field "vertices") unless the points are
// finite and span 3D: at least 4 distinct points, not coplanar or collinear
// exactly (CGAL's predicates) nor up to rounding (smallest singular value of
// the centred points at most 1e-9 of the largest). ConvexHullVertices and
// ComputeMvee refuse the same inputs with the same messages.
void CheckSpansThreeDimensions(const std::vector<Eigen::Vector3d>& points);

}  // namespace occ::internal
