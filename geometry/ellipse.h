// Ellipses and conics in pixel coordinates.
//
// Conventions (SPEC section 2), stated once here for all of occbench:
//  - Pixel (u, v): integer coordinates at pixel centres, u right, v down.
//  - Ellipse [cx, cy, a, b, theta]: a >= b > 0, theta in (-pi/2, pi/2] is the
//    angle of the a axis from +u towards +v. Points of the filled ellipse:
//    x = c + T(theta) diag(a, b) y, |y| <= 1, T the rotation by theta.
//  - Conic C (3x3 symmetric): boundary points x = (u, v, 1) satisfy
//    x^T C x = 0, interior x^T C x < 0. ConicFromEllipse scales C so that
//    C = Z^-T diag(1/a^2, 1/b^2, -1) Z^-1, Z = [T c; 0 1].
//  - Dual conic C* (lines l tangent iff l^T C* l = 0):
//    C* = Z diag(a^2, b^2, -1) Z^T, so C*(2,2) = -1 for this scaling.
//    Conics and dual conics are homogeneous: any nonzero multiple is accepted
//    as input (sign included).
#pragma once

#include <Eigen/Core>
#include <optional>

namespace occ {

constexpr double kPi = 3.14159265358979323846;

struct Ellipse {
  double cx = 0, cy = 0;  // centre (px)
  double a = 1, b = 1;    // semi-axes (px), a >= b > 0 when canonical
  double theta = 0;       // angle of the a axis (rad), in (-pi/2, pi/2]

  Eigen::Vector2d center() const { return {cx, cy}; }
  double area() const { return kPi * a * b; }
};

// Wraps an angle into (-pi/2, pi/2] (an axis direction, sign ignored).
double WrapAxisAngle(double theta);

// Canonical form: swaps a and b (turning theta by pi/2) when b > a and wraps
// theta into (-pi/2, pi/2]. Axes must be positive and finite.
Ellipse Canonical(const Ellipse& e);

// True when the fields are finite, a >= b > 0 and theta in (-pi/2, pi/2].
bool IsCanonical(const Ellipse& e);

// 2x2 rotation T(theta): its columns are the a and b axis directions.
Eigen::Matrix2d AxisRotation(double theta);

// Shape matrix S = T diag(a^2, b^2) T^T: interior is (x-c)^T S^-1 (x-c) <= 1.
Eigen::Matrix2d ShapeMatrix(const Ellipse& e);

Eigen::Matrix3d ConicFromEllipse(const Ellipse& e);
Eigen::Matrix3d DualConicFromEllipse(const Ellipse& e);

// The ellipse of a (dual) conic, canonical; nullopt when the matrix is not a
// real, non-degenerate ellipse (hyperbola, parabola, imaginary or degenerate).
std::optional<Ellipse> EllipseFromConic(const Eigen::Matrix3d& C);
std::optional<Ellipse> EllipseFromDualConic(const Eigen::Matrix3d& C_star);

// Axis-aligned bounding box [x, y, w, h] of the filled ellipse (continuous
// coordinates; half-widths sqrt(a^2 cos^2 + b^2 sin^2) and the like).
Eigen::Vector4d BoundingBox(const Ellipse& e);

// Boundary point at parameter t: c + T diag(a, b) (cos t, sin t).
Eigen::Vector2d PointAt(const Ellipse& e, double t);

// Value of the normalised implicit function: |T^T (x - c) / (a, b)|^2 - 1;
// negative inside, zero on the boundary.
double ImplicitValue(const Ellipse& e, const Eigen::Vector2d& x);

}  // namespace occ
