// Ellipsoids and quadrics in 3D (millimetres).
//
// Ellipsoid (SPEC section 2): center (3), axes (3 semi-axis lengths,
// descending), R (3x3, column k is the unit direction of axis k, det R = +1
// when canonical). Interior: |diag(1/axes) R^T (x - center)| <= 1.
// Dual quadric: Q* = Z diag(a^2, b^2, c^2, -1) Z^T with Z = [R center; 0 1].
// Quadric: Q = Z^-T diag(1/a^2, 1/b^2, 1/c^2, -1) Z^-1 (x^T Q x < 0 inside).
// (Dual) quadrics are homogeneous: any nonzero multiple is accepted as input.
#pragma once

#include <Eigen/Core>
#include <optional>

namespace occ {

struct Ellipsoid {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d axes = Eigen::Vector3d::Ones();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();

  double volume() const;
  // Shape matrix A = R diag(axes^2) R^T: interior (x-c)^T A^-1 (x-c) <= 1.
  Eigen::Matrix3d ShapeMatrix() const;
};

// Axes sorted descending (columns of R permuted with them), det R = +1 (the
// last column flipped when needed), columns re-orthonormalised.
Ellipsoid Canonical(const Ellipsoid& e);
bool IsCanonical(const Ellipsoid& e, double tol = 1e-9);

// From a centre and a symmetric positive definite shape matrix A.
std::optional<Ellipsoid> EllipsoidFromShape(const Eigen::Vector3d& center,
                                            const Eigen::Matrix3d& A);

Eigen::Matrix4d QuadricFromEllipsoid(const Ellipsoid& e);
Eigen::Matrix4d DualQuadricFromEllipsoid(const Ellipsoid& e);

// nullopt when the matrix is not a real, non-degenerate ellipsoid.
std::optional<Ellipsoid> EllipsoidFromQuadric(const Eigen::Matrix4d& Q);
std::optional<Ellipsoid> EllipsoidFromDualQuadric(const Eigen::Matrix4d& Q_star);

// |diag(1/axes) R^T (x - center)|^2: <= 1 inside.
double NormalisedRadiusSquared(const Ellipsoid& e, const Eigen::Vector3d& x);

// Angle (rad, in [0, pi/2]) between the major axes (column 0 of R) of two
// ellipsoids, the sign of an axis ignored.
double MajorAxisAngle(const Ellipsoid& a, const Ellipsoid& b);

}  // namespace occ
