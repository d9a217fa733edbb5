// Random shapes and cameras for geometry tests (fixed seeds).
#pragma once

#include <Eigen/Geometry>
#include <random>

#include "geometry/ellipse.h"
#include "geometry/ellipsoid.h"

namespace occ::test {

inline Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> N(0, 1);
  Eigen::Quaterniond q(N(rng), N(rng), N(rng), N(rng));
  return q.normalized().toRotationMatrix();
}

inline Ellipse RandomEllipse(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0, 1);
  Ellipse e;
  e.cx = 640 * U(rng);
  e.cy = 480 * U(rng);
  e.a = 2 + 200 * U(rng);
  e.b = e.a * (0.05 + 0.95 * U(rng));
  e.theta = WrapAxisAngle(kPi * (U(rng) - 0.5));
  return e;
}

inline Ellipsoid RandomEllipsoid(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0, 1);
  Ellipsoid e;
  e.center = Eigen::Vector3d(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5) * 200;
  e.axes = Eigen::Vector3d(5 + 60 * U(rng), 5 + 60 * U(rng), 5 + 60 * U(rng));
  e.R = RandomRotation(rng);
  return Canonical(e);
}

// Surface point of an ellipsoid from a direction on the unit sphere.
inline Eigen::Vector3d SurfacePoint(const Ellipsoid& e, const Eigen::Vector3d& unit) {
  return e.center + e.R * e.axes.cwiseProduct(unit);
}

}  // namespace occ::test
