#include "geometry/offsets.h"

#include <Eigen/Dense>
#include <cmath>

namespace occ {

Square SquareFromBox(const Eigen::Vector4d& bbox) {
  return {bbox[0] + bbox[2] / 2, bbox[1] + bbox[3] / 2, std::hypot(bbox[2], bbox[3])};
}

double VisibilityScale(const Ellipse& e, const Square& q) {
  return q.l / (2 * std::hypot(e.a, e.b));
}

Offsets OffsetsFromEllipse(const Ellipse& e, const Square& q) {
  const double s = VisibilityScale(e, q);
  Offsets d;
  d[kDx] = s * (e.cx - q.x) / q.l;
  d[kDy] = s * (e.cy - q.y) / q.l;
  d[kDa] = std::log(2 * s * e.a / q.l);
  d[kDb] = std::log(2 * s * e.b / q.l);
  d[kDtheta] = e.theta / kPi;
  // log((s + 1) / 2) = log1p((s - 1) / 2), accurate as s -> 1.
  d[kDs] = std::log1p((s - 1) / 2);
  return d;
}

namespace {

// s' = 2 exp(ds) - 1 = 1 + 2 expm1(ds): exact near s' = 1, and as exact as
// the subtraction allows near s' = 0.
double ScaleFromOffset(double ds) { return 1 + 2 * std::expm1(ds); }

bool AllFinite(const Offsets& d) {
  for (double v : d)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

std::optional<Ellipse> EllipseFromOffsets(const Offsets& d, const Square& q) {
  if (!AllFinite(d) || !(q.l > 0)) return std::nullopt;
  const double s = ScaleFromOffset(d[kDs]);
  if (!(s > 0)) return std::nullopt;
  Ellipse e;
  e.cx = q.x + d[kDx] * q.l / s;
  e.cy = q.y + d[kDy] * q.l / s;
  e.a = std::exp(d[kDa]) * q.l / (2 * s);
  e.b = std::exp(d[kDb]) * q.l / (2 * s);
  e.theta = kPi * d[kDtheta];
  if (!(e.a > 0) || !(e.b > 0) || !std::isfinite(e.a) || !std::isfinite(e.b)) return std::nullopt;
  return Canonical(e);
}

double RectifiedAngleDifference(double theta_g, double theta_p) {
  const double phi = theta_g - theta_p;
  const double s = std::sin(phi), c = std::cos(phi);
  // Eq. 3. atan2(s, c) for c >= 0 is in [-pi/2, pi/2]; for c < 0 the angle
  // of (-s, -c) is phi - pi (mod 2 pi), also in (-pi/2, pi/2). The end -pi/2
  // is mapped to +pi/2 so the range is (-pi/2, pi/2] as the paper states.
  double r = c >= 0 ? std::atan2(s, c) : std::atan2(-s, -c);
  if (r <= -kPi / 2) r += kPi;
  return r;
}

double RectifiedThetaOffsetDifference(double dtheta_g, double dtheta_p) {
  return RectifiedAngleDifference(kPi * dtheta_g, kPi * dtheta_p) / kPi;
}

std::optional<Ellipse> NormalisedEllipse(const Offsets& d) {
  if (!AllFinite(d)) return std::nullopt;
  const double s = ScaleFromOffset(d[kDs]);
  if (!(s > 0)) return std::nullopt;
  Ellipse e;
  e.cx = d[kDx] / s;
  e.cy = d[kDy] / s;
  e.a = 0.5 * std::exp(d[kDa]) / s;
  e.b = 0.5 * std::exp(d[kDb]) / s;
  e.theta = kPi * d[kDtheta];
  return e;
}

Ellipse NormaliseByQ(const Ellipse& e, const Square& q) {
  return {(e.cx - q.x) / q.l, (e.cy - q.y) / q.l, e.a / q.l, e.b / q.l, e.theta};
}

double GaussianKL(const Ellipse& g, const Ellipse& p) {
  const Eigen::Matrix2d Sg = ShapeMatrix(g);
  // Sp^-1 = T diag(1/a^2, 1/b^2) T^T, formed directly (no inversion).
  const Eigen::Matrix2d T = AxisRotation(p.theta);
  const Eigen::Matrix2d Sp_inv =
      T * Eigen::Vector2d(1 / (p.a * p.a), 1 / (p.b * p.b)).asDiagonal() * T.transpose();
  const Eigen::Vector2d dm = p.center() - g.center();
  // ln(det Sp / det Sg) = 2 ln(ap bp / (ag bg)).
  return 0.5 * (Sp_inv * Sg).trace() + 0.5 * dm.dot(Sp_inv * dm) - 1 +
         std::log((p.a * p.b) / (g.a * g.b));
}

double NormalisedDivergence(const Ellipse& g, const Ellipse& p, const Square& q) {
  return GaussianKL(NormaliseByQ(g, q), NormaliseByQ(p, q));
}

}  // namespace occ
