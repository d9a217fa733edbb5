// Exact intersection area of two filled ellipses.
//
// Areas and their ratios are affine invariant, so the rounder ellipse is
// mapped to the unit circle (areas scale by a * b) and the other becomes
// E = {d + M u : |u| <= 1}, det M > 0, N = M^-1. A point p(t) = (cos t, sin t)
// of the circle lies inside E iff f(t) = |N (p(t) - d)|^2 - 1 < 0, a
// trigonometric polynomial of degree 2; with z = e^(it), z^2 f is a quartic
// whose roots on |z| = 1 are the boundary crossings (companion matrix
// eigenvalues, then Newton on f). The crossings, in circle order, are also in
// order along E (both run counter-clockwise around the convex intersection),
// so the intersection is the polygon of the crossings plus, for each pair of
// consecutive crossings, the segment cut from the circle (when its arc lies
// inside E) or from E (otherwise): (dt - sin dt) / 2 and
// det M (ds - sin ds) / 2. Without crossings the two are nested or disjoint.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <complex>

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
    return d * d2 / 12 *
           (1 - d2 / 20 * (1 - d2 / 42 * (1 - d2 / 72 * (1 - d2 / 110))));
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

  double Derivative(double t) const {
    return -k1c * std::sin(t) + k1s * std::cos(t) - 2 * k2c * std::sin(2 * t) +
           2 * k2s * std::cos(2 * t);
  }
};

// f evaluated from its geometric definition (better conditioned than the
// coefficients when d is large).
double InsideValue(const DiscEllipse& p, double t) {
  const Eigen::Vector2d q(std::cos(t) - p.d.x(), std::sin(t) - p.d.y());
  return (p.N * q).squaredNorm() - 1;
}

using Complex = std::complex<double>;

// Eigenvalues of a 4x4 complex upper Hessenberg matrix (overwritten) by
// shifted QR with Givens rotations, Wilkinson shifts and deflation; false when
// it does not converge.
bool HessenbergEigenvalues(Complex H[4][4], Complex* ev) {
  double norm = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) norm = std::max(norm, std::abs(H[i][j]));
  }
  int hi = 3, iter = 0;
  while (hi >= 0) {
    int l = hi;
    for (; l > 0; --l) {
      double s = std::abs(H[l - 1][l - 1]) + std::abs(H[l][l]);
      if (s == 0) s = norm;
      if (std::abs(H[l][l - 1]) <= 1e-16 * s) break;
    }
    if (l == hi) {
      ev[hi] = H[hi][hi];
      --hi;
      iter = 0;
      continue;
    }
    if (++iter > 100) return false;
    Complex mu;
    if (iter % 10 == 0) {  // exceptional shift, breaks cycles
      mu = H[hi][hi] + std::abs(H[hi][hi - 1].real()) +
           (hi >= 2 ? std::abs(H[hi - 1][hi - 2].real()) : 0.0);
    } else {  // eigenvalue of the trailing 2x2 block closer to H[hi][hi]
      const Complex a = H[hi - 1][hi - 1], b = H[hi - 1][hi];
      const Complex c = H[hi][hi - 1], d = H[hi][hi];
      const Complex half = 0.5 * (a - d);
      const Complex root = std::sqrt(half * half + b * c);
      const Complex m1 = 0.5 * (a + d) + root, m2 = 0.5 * (a + d) - root;
      mu = std::abs(m1 - d) < std::abs(m2 - d) ? m1 : m2;
    }
    for (int k = l; k <= hi; ++k) H[k][k] -= mu;
    double cs[3];
    Complex sn[3];
    for (int k = l; k < hi; ++k) {  // H - mu = Q R
      const Complex x = H[k][k], y = H[k + 1][k];
      const double ax = std::abs(x), r = std::hypot(ax, std::abs(y));
      double c = 1;
      Complex s = 0;
      if (r > 0) {
        c = ax / r;
        s = ax > 0 ? (x / ax) * std::conj(y) / r : std::conj(y) / std::abs(y);
      }
      cs[k - l] = c;
      sn[k - l] = s;
      for (int j = k; j <= hi; ++j) {
        const Complex u = H[k][j], v = H[k + 1][j];
        H[k][j] = c * u + s * v;
        H[k + 1][j] = -std::conj(s) * u + c * v;
      }
    }
    for (int k = l; k < hi; ++k) {  // R Q
      const double c = cs[k - l];
      const Complex s = sn[k - l];
      for (int i = l; i <= std::min(k + 1, hi); ++i) {
        const Complex u = H[i][k], v = H[i][k + 1];
        H[i][k] = c * u + std::conj(s) * v;
        H[i][k + 1] = -s * u + c * v;
      }
    }
    for (int k = l; k <= hi; ++k) H[k][k] += mu;
  }
  return true;
}

// Candidate parameters of the points where f vanishes; returns their number.
// Roots found slightly off the unit circle (near tangencies) are kept: they
// come in pairs z, 1/conj(z) with one argument and are merged later.
int CandidateRoots(const TrigPoly& f, double* t) {
  const Complex c4(0.5 * f.k2c, -0.5 * f.k2s), c3(0.5 * f.k1c, -0.5 * f.k1s);
  const double scale = std::max({std::abs(c4), std::abs(c3), std::abs(f.k0)});
  int n = 0;
  if (std::abs(c4) > 1e-9 * scale) {
    // Companion matrix of z^4 + q3 z^3 + q2 z^2 + q1 z + q0, |q0| = 1 (the
    // quartic is self-inversive).
    Complex H[4][4] = {};
    H[1][0] = H[2][1] = H[3][2] = 1;
    H[0][3] = -std::conj(c4) / c4;
    H[1][3] = -std::conj(c3) / c4;
    H[2][3] = -f.k0 / c4;
    H[3][3] = -c3 / c4;
    Complex z[4];
    if (!HessenbergEigenvalues(H, z)) return 0;
    for (int i = 0; i < 4; ++i) {
      const double r = std::abs(z[i]);
      if (r > 0 && std::abs(std::log(r)) < 1e-3) t[n++] = std::arg(z[i]);
    }
  } else if (std::abs(c3) > 1e-9 * scale) {
    // The second harmonic is negligible (E nearly a circle):
    // k0 + rho cos(t - phi) = 0, then polished on the full f.
    const double rho = std::hypot(f.k1c, f.k1s);
    const double phi = std::atan2(f.k1s, f.k1c);
    const double c = -f.k0 / rho;
    if (std::abs(c) <= 1 + 1e-6) {
      const double w = std::acos(std::clamp(c, -1.0, 1.0));
      t[n++] = phi + w;
      t[n++] = phi - w;
    }
  }
  return n;
}

// Newton on f, each step kept only when it lowers |f| (a near-double root
// stays where it is rather than wandering off).
double Polish(const DiscEllipse& p, const TrigPoly& f, double t) {
  double ft = InsideValue(p, t);
  for (int iter = 0; iter < 8 && ft != 0; ++iter) {
    const double df = f.Derivative(t);
    if (df == 0) break;
    const double step = ft / df;
    if (!(std::abs(step) < 0.1)) break;
    const double t_new = t - step;
    const double f_new = InsideValue(p, t_new);
    if (!(std::abs(f_new) < std::abs(ft))) break;
    t = t_new;
    ft = f_new;
    if (std::abs(step) < 1e-15) break;
  }
  return WrapTwoPi(t);
}

// Area of the unit disc intersected with E.
double DiscEllipseArea(const DiscEllipse& p) {
  const double nested = std::min(kPi, kPi * p.det);
  const Eigen::Matrix2d G = p.N.transpose() * p.N;
  const Eigen::Vector2d nd = p.N * p.d;
  const Eigen::Vector2d g = p.N.transpose() * nd;
  const TrigPoly f{0.5 * (G(0, 0) + G(1, 1)) + nd.squaredNorm() - 1,
                   -2 * g.x(), -2 * g.y(), 0.5 * (G(0, 0) - G(1, 1)), G(0, 1)};
  const double ref = 0.5 * (G(0, 0) + G(1, 1)) + nd.squaredNorm() + 1 +
                     2 * g.norm();
  const double size = std::max({std::abs(f.k0), std::abs(f.k1c),
                                std::abs(f.k1s), std::abs(f.k2c),
                                std::abs(f.k2s)});
  if (size <= 1e-13 * ref) return nested;  // the boundaries coincide

  double t[4];
  const int candidates = CandidateRoots(f, t);
  for (int i = 0; i < candidates; ++i) t[i] = Polish(p, f, t[i]);
  std::sort(t, t + candidates);

  // Parameters on E of the crossings, merging coincident ones.
  double ts[4], s[4];
  Eigen::Vector2d pts[4];
  int n = 0;
  for (int i = 0; i < candidates; ++i) {
    const Eigen::Vector2d pt(std::cos(t[i]), std::sin(t[i]));
    const Eigen::Vector2d u = p.N * (pt - p.d);
    const double si = std::atan2(u.y(), u.x());
    if (n > 0 && t[i] - ts[n - 1] < kMerge &&
        std::abs(WrapPi(si - s[n - 1])) < kMerge) {
      continue;
    }
    ts[n] = t[i];
    s[n] = si;
    pts[n] = pt;
    ++n;
  }
  if (n > 1 && ts[0] + kTwoPi - ts[n - 1] < kMerge &&
      std::abs(WrapPi(s[0] - s[n - 1])) < kMerge) {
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
    const int j = (i + 1) % n;
    const double dt = j == 0 ? ts[0] + kTwoPi - ts[i] : ts[j] - ts[i];
    if (InsideValue(p, ts[i] + 0.5 * dt) < 0) {
      area += SegmentArea(dt);
    } else {
      area += p.det * SegmentArea(WrapTwoPi(s[j] - s[i]));
    }
  }
  return std::clamp(area, 0.0, nested);
}

bool IsValid(const Ellipse& e) {
  return std::isfinite(e.cx) && std::isfinite(e.cy) && std::isfinite(e.a) &&
         std::isfinite(e.b) && std::isfinite(e.theta) && e.a > 0 && e.b > 0;
}

double Aspect(const Ellipse& e) { return std::max(e.a / e.b, e.b / e.a); }

// Maps `unit` to the unit circle; `other` becomes E. Returns a * b of `unit`.
double Normalise(const Ellipse& unit, const Ellipse& other, DiscEllipse* p) {
  const double c = std::cos(unit.theta), s = std::sin(unit.theta);
  const double dx = other.cx - unit.cx, dy = other.cy - unit.cy;
  p->d = Eigen::Vector2d((c * dx + s * dy) / unit.a,
                         (-s * dx + c * dy) / unit.b);
  const double cr = std::cos(other.theta - unit.theta);
  const double sr = std::sin(other.theta - unit.theta);
  // M = diag(1/a, 1/b) R(other - unit) diag(a', b').
  p->M << cr * other.a / unit.a, -sr * other.b / unit.a,
      sr * other.a / unit.b, cr * other.b / unit.b;
  // N = M^-1 = diag(1/a', 1/b') R(unit - other) diag(a, b).
  p->N << cr * unit.a / other.a, sr * unit.b / other.a,
      -sr * unit.a / other.b, cr * unit.b / other.b;
  p->det = (other.a * other.b) / (unit.a * unit.b);
  return unit.a * unit.b;
}

// Normalises the rounder ellipse (the better conditioned map); returns the
// intersection area in normalised units and the area scale.
double NormalisedArea(const Ellipse& e1, const Ellipse& e2, double* scale,
                      double* det) {
  DiscEllipse p;
  *scale = Aspect(e2) < Aspect(e1) ? Normalise(e2, e1, &p)
                                   : Normalise(e1, e2, &p);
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
