// Random rotations, shapes and surface points for tests (std::mt19937_64,
// fixed seeds). Portable: uniforms from the generator's bits, not std
// distributions (whose values differ between standard libraries), and
// draws taken in the order written (each in its own statement or a braced
// list; a constructor's arguments are evaluated in no set order).
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "geometry/ellipse.h"
#include "geometry/ellipsoid.h"

namespace occ::test {

// Uniform in [0, 1) from 53 random bits.
inline double Uniform(std::mt19937_64& rng) { return (rng() >> 11) * 0x1.0p-53; }

// Uniform on SO(3): Shoemake's unit quaternion from three uniforms, as
// scenes/layout.h's RandomRotation draws it from an occ::Rng.
inline Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  const double u1 = Uniform(rng), u2 = Uniform(rng), u3 = Uniform(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  const Eigen::Quaterniond q(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2),
                             a * std::cos(2 * kPi * u2), b * std::sin(2 * kPi * u3));
  return q.normalized().toRotationMatrix();
}

// An ellipse in a 640x480 image: centre anywhere, a in [2, 202], b/a in
// [0.05, 1].
inline Ellipse RandomEllipse(std::mt19937_64& rng) {
  Ellipse e;
  e.cx = 640 * Uniform(rng);
  e.cy = 480 * Uniform(rng);
  e.a = 2 + 200 * Uniform(rng);
  e.b = e.a * (0.05 + 0.95 * Uniform(rng));
  e.theta = WrapAxisAngle(kPi * (Uniform(rng) - 0.5));
  return e;
}

// A canonical ellipsoid: centre in a 200 mm cube about the origin, axes in
// [5, 65] mm, a random rotation.
inline Ellipsoid RandomEllipsoid(std::mt19937_64& rng) {
  Ellipsoid e;
  e.center = Eigen::Vector3d{Uniform(rng) - 0.5, Uniform(rng) - 0.5, Uniform(rng) - 0.5} * 200;
  e.axes = Eigen::Vector3d{5 + 60 * Uniform(rng), 5 + 60 * Uniform(rng), 5 + 60 * Uniform(rng)};
  e.R = RandomRotation(rng);
  return Canonical(e);
}

// Surface point of an ellipsoid from a direction on the unit sphere.
inline Eigen::Vector3d SurfacePoint(const Ellipsoid& e, const Eigen::Vector3d& unit) {
  return e.center + e.R * e.axes.cwiseProduct(unit);
}

}  // namespace occ::test
