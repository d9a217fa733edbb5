#include "geometry/ellipse.h"

#include <Eigen/Dense>
#include <cmath>

namespace occ {

double WrapAxisAngle(double theta) {
  // Into (-pi/2, pi/2]: an axis direction has period pi.
  double t = std::fmod(theta, kPi);  // (-pi, pi)
  if (t > kPi / 2) t -= kPi;
  if (t <= -kPi / 2) t += kPi;
  return t;
}

Ellipse Canonical(const Ellipse& e) {
  Ellipse c = e;
  if (c.b > c.a) {
    std::swap(c.a, c.b);
    c.theta += kPi / 2;
  }
  c.theta = WrapAxisAngle(c.theta);
  return c;
}

bool IsCanonical(const Ellipse& e) {
  return std::isfinite(e.cx) && std::isfinite(e.cy) && std::isfinite(e.a) && std::isfinite(e.b) &&
         std::isfinite(e.theta) && e.b > 0 && e.a >= e.b && e.theta > -kPi / 2 &&
         e.theta <= kPi / 2;
}

Eigen::Matrix2d AxisRotation(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix2d T;
  T << c, -s, s, c;
  return T;
}

Eigen::Matrix2d ShapeMatrix(const Ellipse& e) {
  const Eigen::Matrix2d T = AxisRotation(e.theta);
  return T * Eigen::Vector2d(e.a * e.a, e.b * e.b).asDiagonal() * T.transpose();
}

namespace {

Eigen::Matrix3d Frame(const Ellipse& e) {
  Eigen::Matrix3d Z = Eigen::Matrix3d::Identity();
  Z.topLeftCorner<2, 2>() = AxisRotation(e.theta);
  Z(0, 2) = e.cx;
  Z(1, 2) = e.cy;
  return Z;
}

}  // namespace

Eigen::Matrix3d ConicFromEllipse(const Ellipse& e) {
  // Z^-T diag(1/a^2, 1/b^2, -1) Z^-1 written out: with S^-1 the inverse
  // shape matrix, C = [S^-1, -S^-1 c; -c^T S^-1, c^T S^-1 c - 1].
  const Eigen::Matrix2d T = AxisRotation(e.theta);
  const Eigen::Matrix2d S_inv =
      T * Eigen::Vector2d(1 / (e.a * e.a), 1 / (e.b * e.b)).asDiagonal() * T.transpose();
  const Eigen::Vector2d c = e.center();
  Eigen::Matrix3d C;
  C.topLeftCorner<2, 2>() = S_inv;
  C.topRightCorner<2, 1>() = -S_inv * c;
  C.bottomLeftCorner<1, 2>() = (-S_inv * c).transpose();
  C(2, 2) = c.dot(S_inv * c) - 1;
  return C;
}

Eigen::Matrix3d DualConicFromEllipse(const Ellipse& e) {
  const Eigen::Matrix3d Z = Frame(e);
  return Z * Eigen::Vector3d(e.a * e.a, e.b * e.b, -1).asDiagonal() * Z.transpose();
}

namespace {

// Ellipse from a centre and a shape matrix S (interior (x-c)^T S^-1 (x-c) <=
// 1); nullopt unless S is symmetric positive definite.
std::optional<Ellipse> EllipseFromShape(const Eigen::Vector2d& c, const Eigen::Matrix2d& S_in) {
  if (!c.allFinite() || !S_in.allFinite()) return std::nullopt;
  const Eigen::Matrix2d S = 0.5 * (S_in + S_in.transpose());
  // Closed-form eigen decomposition of a symmetric 2x2 matrix.
  const double p = 0.5 * (S(0, 0) + S(1, 1));
  const double q = 0.5 * (S(0, 0) - S(1, 1));
  const double r = std::hypot(q, S(0, 1));
  const double l1 = p + r, l2 = p - r;
  if (!(l2 > 0) || !std::isfinite(l1)) return std::nullopt;
  Ellipse e;
  e.cx = c.x();
  e.cy = c.y();
  e.a = std::sqrt(l1);
  e.b = std::sqrt(l2);
  // Major eigenvector angle: 0.5 atan2(2 S01, S00 - S11).
  e.theta = r > 0 ? 0.5 * std::atan2(S(0, 1), q) : 0.0;
  if (!(e.b > 0)) return std::nullopt;
  return Canonical(e);
}

}  // namespace

std::optional<Ellipse> EllipseFromDualConic(const Eigen::Matrix3d& C_in) {
  if (!C_in.allFinite()) return std::nullopt;
  const Eigen::Matrix3d C = 0.5 * (C_in + C_in.transpose());
  // C* = [S - c c^T, -c; -c^T, -1] up to scale k: C(2,2) = -k.
  const double k = -C(2, 2);
  const double norm = C.cwiseAbs().maxCoeff();
  if (!(norm > 0) || std::abs(k) <= 1e-14 * norm) return std::nullopt;
  const Eigen::Matrix3d N = C / k;
  const Eigen::Vector2d c = -N.topRightCorner<2, 1>();
  const Eigen::Matrix2d S = N.topLeftCorner<2, 2>() + c * c.transpose();
  return EllipseFromShape(c, S);
}

std::optional<Ellipse> EllipseFromConic(const Eigen::Matrix3d& C_in) {
  if (!C_in.allFinite()) return std::nullopt;
  const Eigen::Matrix3d C = 0.5 * (C_in + C_in.transpose());
  // C = k [S^-1, -S^-1 c; ., c^T S^-1 c - 1]: centre from the 2x2 block.
  const Eigen::Matrix2d A = C.topLeftCorner<2, 2>();
  const double det = A.determinant();
  const double norm = A.cwiseAbs().maxCoeff();
  if (!(norm > 0) || !(det > 1e-14 * norm * norm)) return std::nullopt;
  const Eigen::Vector2d c = -A.ldlt().solve(C.topRightCorner<2, 1>());
  // k = -(C22 - c^T A c): the value at the centre is -k.
  const double k = c.dot(A * c) - C(2, 2);
  if (!(std::abs(k) > 0)) return std::nullopt;
  const Eigen::Matrix2d S_inv = A / k;
  // S_inv must be positive definite (real ellipse): det > 0 holds, trace > 0.
  if (!(S_inv.trace() > 0)) return std::nullopt;
  return EllipseFromShape(c, S_inv.inverse());
}

Eigen::Vector4d BoundingBox(const Ellipse& e) {
  const double c = std::cos(e.theta), s = std::sin(e.theta);
  const double hw = std::sqrt(e.a * e.a * c * c + e.b * e.b * s * s);
  const double hh = std::sqrt(e.a * e.a * s * s + e.b * e.b * c * c);
  return {e.cx - hw, e.cy - hh, 2 * hw, 2 * hh};
}

Eigen::Vector2d PointAt(const Ellipse& e, double t) {
  return e.center() + AxisRotation(e.theta) * Eigen::Vector2d(e.a * std::cos(t), e.b * std::sin(t));
}

double ImplicitValue(const Ellipse& e, const Eigen::Vector2d& x) {
  const Eigen::Vector2d y = AxisRotation(e.theta).transpose() * (x - e.center());
  const double u = y.x() / e.a, v = y.y() / e.b;
  return u * u + v * v - 1;
}

}  // namespace occ
