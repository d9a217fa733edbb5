// CGAL::Approximate_min_ellipsoid_d in 3D with the d-dimensional traits, as
// in CGAL's manual (Bounding_volumes, "Approximate Minimum Enclosing
// Ellipsoid"): Cartesian_d<double> points, MP_Float as the exact type used
// for the achieved epsilon. Run on the raw points, no hull first.
#include "perf/cgal_reference.h"

#include <CGAL/Approximate_min_ellipsoid_d.h>
#include <CGAL/Approximate_min_ellipsoid_d_traits_d.h>
#include <CGAL/Cartesian_d.h>
#include <CGAL/MP_Float.h>

#include <string>

#include "geometry/error.h"

namespace occ {

Ellipsoid CgalApproximateMvee(const std::vector<Eigen::Vector3d>& points,
                              double eps) {
  using Kernel = CGAL::Cartesian_d<double>;
  using Traits = CGAL::Approximate_min_ellipsoid_d_traits_d<Kernel, CGAL::MP_Float>;
  using Point = Traits::Point;
  using Ame = CGAL::Approximate_min_ellipsoid_d<Traits>;

  if (!(eps > 0)) {
    throw BadInput("", "eps", "expected eps > 0, got " + std::to_string(eps));
  }
  if (points.size() < 4) {
    throw BadInput("", "vertices", "at least 4 points are needed");
  }
  std::vector<Point> p;
  p.reserve(points.size());
  for (const Eigen::Vector3d& x : points) {
    if (!x.allFinite()) {
      throw BadInput("", "vertices", "non-finite coordinate");
    }
    p.emplace_back(3, x.data(), x.data() + 3);
  }
  Traits traits;
  Ame ame(eps, p.begin(), p.end(), traits);
  if (!ame.is_full_dimensional()) {
    throw BadInput("", "vertices", "points do not span 3D");
  }
  Ellipsoid e;
  auto center = ame.center_cartesian_begin();
  auto lengths = ame.axes_lengths_begin();
  for (int k = 0; k < 3; ++k) {
    e.center[k] = center[k];
    e.axes[k] = lengths[k];
    auto direction = ame.axis_direction_cartesian_begin(k);
    for (int r = 0; r < 3; ++r) e.R(r, k) = direction[r];
  }
  if (!e.center.allFinite() || !e.axes.allFinite() || !e.R.allFinite() ||
      !(e.axes.minCoeff() > 0)) {
    throw Failure("CGAL Approximate_min_ellipsoid_d gave a degenerate result");
  }
  return Canonical(e);
}

}  // namespace occ
