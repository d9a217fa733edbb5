// CGAL's Approximate_min_ellipsoid_d, the reference our MVEE is measured
// against in `occbench perf`. Kept in one .cc so its templates compile once.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/ellipsoid.h"

namespace occ {

// CGAL::Approximate_min_ellipsoid_d with the given eps on the raw points,
// converted to our Ellipsoid (canonical).
Ellipsoid CgalApproximateMvee(const std::vector<Eigen::Vector3d>& points, double eps);

}  // namespace occ
