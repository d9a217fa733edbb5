// Exact intersection area of two filled ellipses.
//
// Areas and their ratios are affine invariant, so the rounder ellipse is
// mapped to the unit circle (areas scale by a * b) and the other becomes
// E = {d + M u : |u| <= 1}, det M > 0, N = M^-1. A point p(t) = (cos t, sin t)
// of the circle lies inside E iff f(t) = |N (p(t) - d)|^2 - 1 < 0, a
// trigonometric polynomial of degree 2; its roots, the boundary crossings,
// are those of a real quartic in w = tan((t - t0) / 2), isolated between the
// real roots of its derivatives and polished by Newton on f. The crossings,
// in circle order, are also in order along E (both run counter-clockwise
// around the convex intersection), so the intersection is the polygon of the
// crossings plus, for each pair of consecutive crossings, the segment cut
// from the circle (when its arc lies inside E) or from E (when its arc lies
// inside the circle): (dt - sin dt) / 2 and det M (ds - sin ds) / 2. Without
// crossings the two are nested or disjoint.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "geometry/iou.h"

namespace occ {
namespace {

constexpr double kTwoPi = 2 * kPi;

// Crossings closer than this in both circle and E parameters are one point:
// the sliver between them has area ~ kMerge^3, and keeping both would make
// the parameter difference along E ambiguous modulo 2 pi.
constexpr double kMerge = 1e-7;

// (d - sin d) / 2: the area between the unit circle and the chord that cuts
// off an arc of angle d in [0, 2 pi]; a series where d - sin d cancels.
double SegmentArea(double d) {
  if (d < 0.1) {
    const double d2 = d * d;
    return d * d2 / 12 * (1 - d2 / 20 * (1 - d2 / 42 * (1 - d2 / 72 * (1 - d2 / 110))));
  }
  return 0.5 * (d - std::sin(d));
}

// Wraps an angle into [0, 2 pi).
double WrapTwoPi(double t) {
  t = std::fmod(t, kTwoPi);
  if (t < 0) t += kTwoPi;
  return t >= kTwoPi ? 0.0 : t;
}

// Wraps an angle difference into (-pi, pi].
double WrapPi(double t) {
  t = WrapTwoPi(t);
  return t > kPi ? t - kTwoPi : t;
}

// The unit disc against E = {d + M u : |u| <= 1}, det M = det > 0, N = M^-1.
struct DiscEllipse {
  Eigen::Vector2d d;
  Eigen::Matrix2d M, N;
  double det;
};

// f(t) = k0 + k1c cos t + k1s sin t + k2c cos 2t + k2s sin 2t.
struct TrigPoly {
  double k0, k1c, k1s, k2c, k2s;

  // f'(t) from c = cos t, s = sin t.
  double Derivative(double c, double s) const {
    return -k1c * s + k1s * c - 4 * k2c * s * c + 2 * k2s * (c * c - s * s);
  }
};

// f from c = cos t, s = sin t by its geometric definition (better conditioned
// than the coefficients when d is large).
double InsideValue(const DiscEllipse& p, double c, double s) {
  return (p.N * Eigen::Vector2d(c - p.d.x(), s - p.d.y())).squaredNorm() - 1;
}
double InsideValue(const DiscEllipse& p, double t) {
  return InsideValue(p, std::cos(t), std::sin(t));
}

// Value of the polynomial q[0] + q[1] w + ... + q[deg] w^deg and its
// derivative.
double Horner(const double* q, int deg, double w, double* derivative) {
  double p = q[deg], dp = 0;
  for (int i = deg - 1; i >= 0; --i) {
    dp = dp * w + p;
    p = p * w + q[i];
  }
  *derivative = dp;
  return p;
}

// The root in [lo, hi] of a polynomial of opposite signs (or a zero) at the
// ends: Newton, falling back on bisection when a step leaves the bracket.
double BracketedRoot(const double* q, int deg, double lo, double hi) {
  double dp;
  const bool neg_lo = Horner(q, deg, lo, &dp) < 0;
  double w = 0.5 * (lo + hi);
  for (int iter = 0; iter < 200; ++iter) {
    const double p = Horner(q, deg, w, &dp);
    if (p == 0) return w;
    ((p < 0) == neg_lo ? lo : hi) = w;
    double next = w - p / dp;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == w || !(hi - lo > 0x1p-52 * std::abs(w))) return next;
    w = next;
  }
  return w;
}

// The real roots in [-bound, bound] of a polynomial of degree deg >= 1 with
// q[deg] != 0, ascending; bound must hold every root (real or complex) so
// that, by Gauss-Lucas, it holds those of the derivatives too. Between
// consecutive real roots of the derivative the polynomial is monotone, and a
// sign change brackets exactly one root. A double root (a tangency of the
// curves) may be missed, which does not change the area.
int RealRoots(const double* q, int deg, double bound, double* roots) {
  if (deg == 1) {
    roots[0] = -q[0] / q[1];
    return std::abs(roots[0]) <= bound ? 1 : 0;
  }
  double dq[4] = {}, ends[5] = {};
  for (int i = 0; i < deg; ++i) dq[i] = (i + 1) * q[i + 1];
  const int critical = RealRoots(dq, deg - 1, bound, ends + 1);
  ends[0] = -bound;
  ends[critical + 1] = bound;
  int n = 0;
  double dp, p_lo = Horner(q, deg, ends[0], &dp);
  for (int i = 0; i <= critical; ++i) {
    const double p_hi = Horner(q, deg, ends[i + 1], &dp);
    if ((p_lo < 0) != (p_hi < 0) || p_lo == 0) {
      roots[n++] = BracketedRoot(q, deg, ends[i], ends[i + 1]);
    }
    p_lo = p_hi;
  }
  return n;
}

// Candidate parameters of the points where f vanishes; returns their number.
// With t = t0 + 2 atan(w), (1 + w^2)^2 f is a real quartic in w whose
// leading coefficient is f(t0 + pi); t0 + pi is the sample of f with the
// largest magnitude, so no root is near w = infinity.
int CandidateRoots(const TrigPoly& f, double* t) {
  constexpr double kH = 0.70710678118654752440;  // cos(pi/4)
  constexpr double kCos[8] = {1, kH, 0, -kH, -1, -kH, 0, kH};
  int best = 0;
  double best_value = -1;
  for (int j = 0; j < 8; ++j) {
    const double value = std::abs(f.k0 + f.k1c * kCos[j] + f.k1s * kCos[(j + 6) % 8] +
                                  f.k2c * kCos[(2 * j) % 8] + f.k2s * kCos[(2 * j + 6) % 8]);
    if (value > best_value) {
      best = j;
      best_value = value;
    }
  }
  // cos and sin of t0 = best pi/4 + pi and of 2 t0.
  const double c1 = -kCos[best], s1 = -kCos[(best + 6) % 8];
  const double c2 = kCos[(2 * best) % 8], s2 = kCos[(2 * best + 6) % 8];
  const double a1 = f.k1c * c1 + f.k1s * s1, b1 = -f.k1c * s1 + f.k1s * c1;
  const double a2 = f.k2c * c2 + f.k2s * s2, b2 = -f.k2c * s2 + f.k2s * c2;
  const double q[5] = {f.k0 + a1 + a2, 2 * b1 + 4 * b2, 2 * f.k0 - 6 * a2, 2 * b1 - 4 * b2,
                       f.k0 - a1 + a2};
  if (!(q[4] != 0)) return 0;
  double bound = 0;
  for (int i = 0; i < 4; ++i) bound = std::max(bound, std::abs(q[i] / q[4]));
  double w[4];
  const int n = RealRoots(q, 4, 1 + bound, w);
  const double t0 = best * (kPi / 4) + kPi;
  for (int i = 0; i < n; ++i) t[i] = t0 + 2 * std::atan(w[i]);
  return n;
}

// Newton on f, each step kept only when it lowers |f| (a near-double root
// stays where it is rather than wandering off).
double Polish(const DiscEllipse& p, const TrigPoly& f, double t) {
  double c = std::cos(t), s = std::sin(t);
  double ft = InsideValue(p, c, s);
  for (int iter = 0; iter < 8 && ft != 0; ++iter) {
    const double df = f.Derivative(c, s);
    if (df == 0) break;
    const double step = ft / df;
    if (!(std::abs(step) < 0.1)) break;
    const double t_new = t - step;
    const double c_new = std::cos(t_new), s_new = std::sin(t_new);
    const double f_new = InsideValue(p, c_new, s_new);
    if (!(std::abs(f_new) < std::abs(ft))) break;
    t = t_new;
    c = c_new;
    s = s_new;
    ft = f_new;
    if (std::abs(step) < 1e-15) break;
  }
  return WrapTwoPi(t);
}

// Area of the unit disc intersected with E.
double DiscEllipseArea(const DiscEllipse& p) {
  // Sufficient tests first (most pairs in scoring are far apart): a
  // separating line normal to d; E within a circle of radius sigma_max(M)
  // about d; the disc mapped by N within the unit circle.
  const double dn = p.d.norm();
  if (dn > 0 && dn - (p.M.transpose() * p.d).norm() / dn >= 1) return 0;
  const double fro2 = p.M.squaredNorm();
  const double smax =
      std::sqrt(0.5 * (fro2 + std::sqrt(std::max(0.0, fro2 * fro2 - 4 * p.det * p.det))));
  if (dn + smax <= 1) return kPi * p.det;
  const Eigen::Vector2d nd = p.N * p.d;
  if (nd.norm() + smax / p.det <= 1) return kPi;  // sigma_max(N) = smax / det

  const double nested = std::min(kPi, kPi * p.det);
  const Eigen::Matrix2d G = p.N.transpose() * p.N;
  const Eigen::Vector2d g = p.N.transpose() * nd;
  const TrigPoly f{0.5 * (G(0, 0) + G(1, 1)) + nd.squaredNorm() - 1, -2 * g.x(), -2 * g.y(),
                   0.5 * (G(0, 0) - G(1, 1)), G(0, 1)};
  const double ref = 0.5 * (G(0, 0) + G(1, 1)) + nd.squaredNorm() + 1 + 2 * g.norm();
  const double size = std::max(
      {std::abs(f.k0), std::abs(f.k1c), std::abs(f.k1s), std::abs(f.k2c), std::abs(f.k2s)});
  if (size <= 1e-13 * ref) return nested;  // the boundaries coincide

  double t[4];
  const int candidates = CandidateRoots(f, t);
  // Keep the candidates that polish to roots (rounding, about
  // eps |N| (1 + |d|) ~ eps sqrt(ref), can fake a sign change near a near
  // miss of the curves).
  int roots = 0;
  const double residual = 1e-9 * std::sqrt(ref);
  for (int i = 0; i < candidates; ++i) {
    const double ti = Polish(p, f, t[i]);
    if (std::abs(InsideValue(p, ti)) <= residual) t[roots++] = ti;
  }
  for (int i = 1; i < roots; ++i) {  // insertion sort
    for (int j = i; j > 0 && t[j] < t[j - 1]; --j) std::swap(t[j], t[j - 1]);
  }

  // Parameters on E of the crossings, merging coincident ones.
  double ts[4], s[4];
  Eigen::Vector2d pts[4];
  int n = 0;
  for (int i = 0; i < roots; ++i) {
    const Eigen::Vector2d pt(std::cos(t[i]), std::sin(t[i]));
    const Eigen::Vector2d u = p.N * (pt - p.d);
    const double si = std::atan2(u.y(), u.x());
    if (n > 0 && t[i] - ts[n - 1] < kMerge && std::abs(WrapPi(si - s[n - 1])) < kMerge) {
      continue;
    }
    ts[n] = t[i];
    s[n] = si;
    pts[n] = pt;
    ++n;
  }
  if (n > 1 && ts[0] + kTwoPi - ts[n - 1] < kMerge && std::abs(WrapPi(s[0] - s[n - 1])) < kMerge) {
    --n;
  }

  if (n < 2) {
    // No crossing: nested (the smaller inside) or disjoint.
    const bool overlap = p.d.squaredNorm() < 1 || nd.squaredNorm() < 1;
    return overlap ? nested : 0.0;
  }

  double area = 0;
  for (int i = 1; i + 1 < n; ++i) {  // the polygon, fanned from pts[0]
    const Eigen::Vector2d e1 = pts[i] - pts[0], e2 = pts[i + 1] - pts[0];
    area += 0.5 * (e1.x() * e2.y() - e1.y() * e2.x());
  }
  for (int i = 0; i < n; ++i) {
    // Between consecutive crossings the boundary of the intersection is the
    // arc (of the circle or of E) that lies inside the other curve. Near a
    // tangency the crossings are inexact and both arcs may test outside:
    // then the lens between them is empty.
    const int j = (i + 1) % n;
    const double dt = j == 0 ? ts[0] + kTwoPi - ts[i] : ts[j] - ts[i];
    const double ds = WrapTwoPi(s[j] - s[i]);
    const double sm = s[i] + 0.5 * ds;
    const bool circle_in = InsideValue(p, ts[i] + 0.5 * dt) < 0;
    const bool e_in = (p.d + p.M * Eigen::Vector2d(std::cos(sm), std::sin(sm))).squaredNorm() < 1;
    const double circle_segment = SegmentArea(dt);
    const double e_segment = p.det * SegmentArea(ds);
    if (circle_in && e_in) {
      area += std::min(circle_segment, e_segment);
    } else if (circle_in) {
      area += circle_segment;
    } else if (e_in) {
      area += e_segment;
    }
  }
  return std::clamp(area, 0.0, nested);
}

bool IsValid(const Ellipse& e) {
  return std::isfinite(e.cx) && std::isfinite(e.cy) && std::isfinite(e.a) && std::isfinite(e.b) &&
         std::isfinite(e.theta) && e.a > 0 && e.b > 0;
}

double Aspect(const Ellipse& e) { return std::max(e.a / e.b, e.b / e.a); }

// Maps `unit` to the unit circle; `other` becomes E. Returns a * b of `unit`.
double Normalise(const Ellipse& unit, const Ellipse& other, DiscEllipse* p) {
  const double c = std::cos(unit.theta), s = std::sin(unit.theta);
  const double dx = other.cx - unit.cx, dy = other.cy - unit.cy;
  p->d = Eigen::Vector2d((c * dx + s * dy) / unit.a, (-s * dx + c * dy) / unit.b);
  const double cr = std::cos(other.theta - unit.theta);
  const double sr = std::sin(other.theta - unit.theta);
  // M = diag(1/a, 1/b) R(other - unit) diag(a', b').
  p->M << cr * other.a / unit.a, -sr * other.b / unit.a, sr * other.a / unit.b,
      cr * other.b / unit.b;
  // N = M^-1 = diag(1/a', 1/b') R(unit - other) diag(a, b).
  p->N << cr * unit.a / other.a, sr * unit.b / other.a, -sr * unit.a / other.b,
      cr * unit.b / other.b;
  p->det = (other.a * other.b) / (unit.a * unit.b);
  return unit.a * unit.b;
}

// Normalises the rounder ellipse (the better conditioned map); returns the
// intersection area in normalised units and the area scale.
double NormalisedArea(const Ellipse& e1, const Ellipse& e2, double* scale, double* det) {
  DiscEllipse p;
  *scale = Aspect(e2) < Aspect(e1) ? Normalise(e2, e1, &p) : Normalise(e1, e2, &p);
  *det = p.det;
  return DiscEllipseArea(p);
}

}  // namespace

double EllipseIntersectionArea(const Ellipse& e1, const Ellipse& e2) {
  if (!IsValid(e1) || !IsValid(e2)) return 0;
  double scale, det;
  const double area = NormalisedArea(e1, e2, &scale, &det);
  return area * scale;
}

double EllipseIoU(const Ellipse& e1, const Ellipse& e2) {
  if (!IsValid(e1) || !IsValid(e2)) return 0;
  double scale, det;
  const double inter = NormalisedArea(e1, e2, &scale, &det);
  const double uni = kPi + kPi * det - inter;
  return uni > 0 ? std::clamp(inter / uni, 0.0, 1.0) : 0.0;
}

}  // namespace occ
