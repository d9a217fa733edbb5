// CGAL::Approximate_min_ellipsoid_d in 3D with the d-dimensional traits, as
// in CGAL's manual (Bounding_volumes, "Approximate Minimum Enclosing
// Ellipsoid"): Cartesian_d<double> points, MP_Float as the exact type used
// for the achieved epsilon. Run on the raw points, no hull first.
#include "perf/cgal_reference.h"

#include <CGAL/Approximate_min_ellipsoid_d.h>
#include <CGAL/Approximate_min_ellipsoid_d_traits_d.h>
#include <CGAL/Cartesian_d.h>
#include <CGAL/MP_Float.h>

#include <Eigen/Dense>
#include <optional>
#include <string>

#include "util/error.h"

namespace occ {

Ellipsoid CgalApproximateMvee(const std::vector<Eigen::Vector3d>& points, double eps) {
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
  // E = {x | x^T A x + x^T b + s - alpha <= 0} with A, b, s the defining
  // matrix, vector and scalar (each returned times alpha, per CGAL's manual)
  // and alpha = (1 + achieved_epsilon) (d + 1). We do not use
  // axes_lengths_begin() with axis_direction_cartesian_begin(): in CGAL 5.5's
  // compute_axes_3 the lengths are sorted descending but the directions
  // ascending, so length k does not belong to direction k.
  const double alpha = (1 + ame.achieved_epsilon()) * 4;
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
  for (int i = 0; i < 3; ++i) {
    b(i) = ame.defining_vector(i);
    for (int j = 0; j < 3; ++j) a(i, j) = ame.defining_matrix(i, j);
  }
  const Eigen::Matrix3d a_inv = a.inverse();
  const Eigen::Vector3d center = -0.5 * a_inv * b;
  const double level = alpha - ame.defining_scalar() + center.dot(a * center);
  const std::optional<Ellipsoid> e = EllipsoidFromShape(center, level * a_inv);
  if (!e) {
    throw Failure("CGAL Approximate_min_ellipsoid_d gave a degenerate result");
  }
  return Canonical(*e);
}

}  // namespace occ
