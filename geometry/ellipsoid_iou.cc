// Intersection volume of two filled ellipsoids.
//
// Volumes and their ratios are affine invariant: the rounder ellipsoid is
// mapped to the unit ball B (volumes scale by |det| of the map), the other
// becomes E = {d + M u : |u| <= 1}, shape S = M M^T. Nested and disjoint
// pairs are decided by extremising quadratics over the unit sphere (then the
// result is exact). Otherwise the volume is the integral over z of the areas
// of the slices: a disc of radius sqrt(1 - z^2) against the slice of E, an
// ellipse of fixed shape K = S_ww - S_wz S_wz^T / S_zz scaled by
// 1 - (z - d_z)^2 / S_zz, centred at d_w + (z - d_z) S_wz / S_zz, each area
// exact (EllipseIntersectionArea). The integral runs over the z-range of the
// intersection (Lagrange duality), split at the kinks where the slices turn
// between crossing and nested; each piece is smoothed by a cubic change of
// variable and integrated by adaptive Gauss-Kronrod (7, 15) quadrature, in a
// fixed order (deterministic).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

#include "geometry/iou.h"

namespace occ {
namespace {

constexpr double kBallVolume = 4 * kPi / 3;

// max over |x| = 1 of x^T A x + 2 b^T x, A symmetric, bounded from above:
// for every l above the largest eigenvalue of A the maximum is at most
// l + b^T (l I - A)^-1 b, with equality at the l where |(l I - A)^-1 b| = 1
// (found by bisection; in the hard case l tends to the eigenvalue).
double MaxOnSphere(const Eigen::Matrix3d& A, const Eigen::Vector3d& b) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
  const Eigen::Vector3d alpha = eig.eigenvalues();  // ascending
  const Eigen::Vector3d beta = eig.eigenvectors().transpose() * b;
  const double bn = beta.norm();
  if (bn == 0) return alpha(2);
  auto norm2 = [&](double l) {
    double s = 0;
    for (int i = 0; i < 3; ++i) s += std::pow(beta(i) / (l - alpha(i)), 2);
    return s;
  };
  double lo = alpha(2), hi = alpha(2) + bn;  // norm2(hi) <= 1
  for (int iter = 0; iter < 100 && lo < hi; ++iter) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (norm2(mid) > 1 ? lo : hi) = mid;
  }
  double value = hi;
  for (int i = 0; i < 3; ++i) {
    if (beta(i) != 0) value += beta(i) * beta(i) / (hi - alpha(i));
  }
  return value;
}

// The Gauss-Kronrod (7, 15) rule (QUADPACK's qk15): Kronrod abscissae from
// the outside in, the Gauss rule on the odd ones.
constexpr double kXgk[8] = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
constexpr double kWgk[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                           0.381830050505118944950369775488975,
                           0.417959183673469387755102040816327};

struct Piece {
  double a, b, fa, fb, value, error;
};

// One Gauss-Kronrod piece; fa = f(a) and fb = f(b) are not in the rule but
// catch an end of the support of f that falls between an end and the
// outermost abscissa, which the rule alone would miss.
template <typename F>
Piece GaussKronrod(const F& f, double a, double b, double fa, double fb) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  const double fc = f(c);
  double kronrod = kWgk[7] * fc, gauss = kWg[3] * fc;
  double f_first = 0, f_last = 0;
  for (int i = 0; i < 7; ++i) {
    const double f1 = f(c - h * kXgk[i]), f2 = f(c + h * kXgk[i]);
    if (i == 0) {
      f_first = f1;
      f_last = f2;
    }
    kronrod += kWgk[i] * (f1 + f2);
    if (i % 2 == 1) gauss += kWg[i / 2] * (f1 + f2);
  }
  double error = std::abs(kronrod - gauss) * h;
  const double gap = h * (1 - kXgk[0]);
  if (f_first == 0 && fa != 0) error += std::abs(fa) * gap;
  if (f_last == 0 && fb != 0) error += std::abs(fb) * gap;
  return {a, b, fa, fb, kronrod * h, error};
}

// Integral of f over [a, b], first cut into `start` equal pieces: the piece
// with the largest error estimate is bisected until the estimates sum below
// max(abs_tol, rel_tol |integral|).
template <typename F>
double Integrate(const F& f, double a, double b, int start, double abs_tol, double rel_tol) {
  constexpr int kMaxPieces = 400;
  std::vector<Piece> pieces;
  pieces.reserve(kMaxPieces + 1);
  double x0 = a, f0 = f(a);
  for (int i = 1; i <= start; ++i) {
    const double x1 = i == start ? b : a + (b - a) * i / start;
    const double f1 = f(x1);
    pieces.push_back(GaussKronrod(f, x0, x1, f0, f1));
    x0 = x1;
    f0 = f1;
  }
  while (static_cast<int>(pieces.size()) < kMaxPieces) {
    double error = 0, sum = 0;
    size_t worst = 0;
    for (size_t i = 0; i < pieces.size(); ++i) {
      error += pieces[i].error;
      sum += pieces[i].value;
      if (pieces[i].error > pieces[worst].error) worst = i;
    }
    if (error <= std::max(abs_tol, rel_tol * std::abs(sum))) break;
    const Piece p = pieces[worst];
    const double mid = 0.5 * (p.a + p.b);
    if (!(mid > p.a && mid < p.b)) break;
    const double f_mid = f(mid);
    pieces[worst] = GaussKronrod(f, p.a, mid, p.fa, f_mid);
    pieces.push_back(GaussKronrod(f, mid, p.b, f_mid, p.fb));
  }
  double sum = 0;
  for (const Piece& p : pieces) sum += p.value;
  return sum;
}

bool IsValid(const Ellipsoid& e) {
  return e.center.allFinite() && e.axes.allFinite() && e.R.allFinite() &&
         (e.axes.array() > 0).all();
}

double Aspect(const Ellipsoid& e) { return e.axes.maxCoeff() / e.axes.minCoeff(); }

// The range of z over B and E = {(y - d)^T P (y - d) <= 1} together, by
// Lagrange duality: each combination lam (|y|^2 - 1) + (1 - lam)
// ((y - d)^T P (y - d) - 1) <= 0, lam in [0, 1], is an ellipsoid holding the
// intersection, so its z-range bounds the true one, and the best bound over
// lam (unimodal in lam; golden-section search) is exact. False when some
// combination is empty: then B and E are disjoint.
bool ZRange(const Eigen::Matrix3d& P, const Eigen::Vector3d& d, double* lo, double* hi) {
  const Eigen::Vector3d pd = P * d;
  const double dpd = d.dot(pd);
  bool empty = false;
  auto bounds = [&](double lam, double* l, double* h) {
    const Eigen::Matrix3d H = lam * Eigen::Matrix3d::Identity() + (1 - lam) * P;
    const Eigen::Matrix3d H_inv = H.inverse();
    const Eigen::Vector3d m = (1 - lam) * (H_inv * pd);
    const double rho = (1 - lam) * pd.dot(m) + lam - (1 - lam) * (dpd - 1);
    if (rho < 0) empty = true;
    const double r = std::sqrt(std::max(0.0, rho * H_inv(2, 2)));
    *l = m.z() - r;
    *h = m.z() + r;
  };
  double l, h;
  bounds(0, lo, hi);
  bounds(1, &l, &h);
  *lo = std::max(*lo, l);
  *hi = std::min(*hi, h);
  constexpr double kGolden = 0.381966011250105151795;
  for (int side = 0; side < 2; ++side) {  // maximise lo, then minimise hi
    auto value = [&](double lam) {
      bounds(lam, &l, &h);
      *lo = std::max(*lo, l);
      *hi = std::min(*hi, h);
      return side == 0 ? l : -h;
    };
    double a = 0, b = 1, x1 = kGolden, x2 = 1 - kGolden;
    double f1 = value(x1), f2 = value(x2);
    for (int iter = 0; iter < 60 && !empty; ++iter) {
      if (f1 < f2) {
        a = x1;
        x1 = x2;
        f1 = f2;
        x2 = b - kGolden * (b - a);
        f2 = value(x2);
      } else {
        b = x2;
        x2 = x1;
        f2 = f1;
        x1 = a + kGolden * (b - a);
        f1 = value(x1);
      }
    }
  }
  return !empty && *hi > *lo;
}

// Slices of B and E perpendicular to z (see the file comment).
struct Slicer {
  Eigen::Vector3d d;
  Eigen::Vector2d swz;
  double szz, axis_a, axis_b, theta;

  // Intersection area of the slices at z; *nested: one slice holds the
  // other.
  double Area(double z, bool* nested = nullptr) const {
    const double zeta = z - d.z();
    const double s2 = 1 - zeta * zeta / szz, rho2 = 1 - z * z;
    if (nested) *nested = false;
    if (!(s2 > 0) || !(rho2 > 0)) return 0.0;
    const double s = std::sqrt(s2), rho = std::sqrt(rho2);
    Ellipse disc, e;
    disc.a = disc.b = rho;
    e.cx = d.x() + zeta * swz.x() / szz;
    e.cy = d.y() + zeta * swz.y() / szz;
    e.a = s * axis_a;
    e.b = s * axis_b;
    e.theta = theta;
    const double area = EllipseIntersectionArea(disc, e);
    if (nested) *nested = area >= (1 - 1e-11) * std::min(disc.area(), e.area());
    return area;
  }
};

// Intersection volume in the frame where `unit` is the unit ball; sets the
// volume scale (|det| of the map) and the volume ratio of `other` to `unit`.
double NormalisedVolume(const Ellipsoid& unit, const Ellipsoid& other, double* scale, double* det) {
  // x = c + R diag(axes) u for both; R need not be exactly orthonormal.
  const Eigen::Matrix3d L1 = unit.R * unit.axes.asDiagonal();
  const Eigen::Matrix3d L2 = other.R * other.axes.asDiagonal();
  *scale = std::abs(L1.determinant());
  *det = std::abs(L2.determinant()) / *scale;
  if (!(*scale > 0) || !(*det > 0) || !std::isfinite(*det)) {
    *det = 0;
    return 0;  // a degenerate R
  }
  const Eigen::Matrix3d L1_inv = L1.inverse();
  const Eigen::Matrix3d M = L1_inv * L2;
  const Eigen::Vector3d d = L1_inv * (other.center - unit.center);
  const double v2 = kBallVolume * *det;

  // Exact nesting and separation (Lagrange duality, see MaxOnSphere).
  const Eigen::Matrix3d A = M.transpose() * M;
  const Eigen::Vector3d b = M.transpose() * d;
  const Eigen::Matrix3d N = M.inverse();
  const Eigen::Vector3d nd = N * d;
  if (d.squaredNorm() + MaxOnSphere(A, b) <= 1) return v2;  // E in B
  const Eigen::Matrix3d P = N.transpose() * N;
  if (nd.squaredNorm() + MaxOnSphere(P, -P * d) <= 1) {  // B in E
    return kBallVolume;
  }
  if (nd.squaredNorm() >= 1 && d.squaredNorm() - MaxOnSphere(-A, -b) >= 1) {
    return 0;  // the point of E nearest the origin lies outside B
  }
  double z0, z1;
  if (!ZRange(P, d, &z0, &z1)) return 0;

  // The slices' shape: K and its axes.
  const Eigen::Matrix3d S = M * M.transpose();
  Slicer slicer;
  slicer.d = d;
  slicer.szz = S(2, 2);
  slicer.swz = S.block<2, 1>(0, 2);
  const Eigen::Matrix2d K =
      S.topLeftCorner<2, 2>() - slicer.swz * slicer.swz.transpose() / slicer.szz;
  const double p = 0.5 * (K(0, 0) + K(1, 1)), q = 0.5 * (K(0, 0) - K(1, 1));
  const double r = std::hypot(q, K(0, 1));
  const double l1 = p + r;
  const double l2 = (*det) * (*det) / (slicer.szz * l1);  // det S / S_zz
  slicer.axis_a = std::sqrt(l1);
  slicer.axis_b = std::sqrt(l2);
  slicer.theta = r > 0 ? 0.5 * std::atan2(K(0, 1), q) : 0.0;

  // Breakpoints: the ends of the range and the kinks where the slices turn
  // between crossing and nested, found by bisection between samples. Next to
  // an end the slices are nested when the extreme point there of E lies
  // inside B, or the pole of B inside E.
  const Eigen::Vector3d top = S.col(2) / std::sqrt(slicer.szz);
  auto inside_e = [&](const Eigen::Vector3d& y) { return (N * (y - d)).squaredNorm() < 1; };
  const bool nested_at[2] = {(d - top).squaredNorm() < 1 || inside_e(-Eigen::Vector3d::UnitZ()),
                             (d + top).squaredNorm() < 1 || inside_e(Eigen::Vector3d::UnitZ())};
  constexpr int kSamples = 16, kMaxKinks = 8;
  std::vector<double> breaks = {z0};
  double z_prev = z0;
  bool nested_prev = nested_at[0];
  for (int i = 0; i <= kSamples; ++i) {
    const double z = i == kSamples ? z1 : z0 + (z1 - z0) * (i + 0.5) / kSamples;
    bool nested = nested_at[1];
    if (i < kSamples) slicer.Area(z, &nested);
    if (nested != nested_prev && static_cast<int>(breaks.size()) <= kMaxKinks) {
      double a = z_prev, c = z;  // the state at a is nested_prev
      while (c - a > 1e-7 * (z1 - z0)) {
        const double mid = 0.5 * (a + c);
        bool n_mid;
        slicer.Area(mid, &n_mid);
        (n_mid == nested_prev ? a : c) = mid;
      }
      breaks.push_back(0.5 * (a + c));
    }
    z_prev = z;
    nested_prev = nested;
  }
  breaks.push_back(z1);

  // Between breakpoints, z = p + (q - p) (3 t^2 - 2 t^3), t in [0, 1]: the
  // (z - p)^(3/2) behaviour at a kink or a touching end becomes t^3.
  const int pieces = static_cast<int>(breaks.size()) - 1;
  auto integrand = [&](double tau) {
    const int k = std::clamp(static_cast<int>(tau), 0, pieces - 1);
    const double t = tau - k, lo = breaks[k], hi = breaks[k + 1];
    const double jacobian = 6 * t * (1 - t) * (hi - lo);
    if (!(jacobian > 0)) return 0.0;
    return slicer.Area(lo + (hi - lo) * t * t * (3 - 2 * t)) * jacobian;
  };
  const double volume =
      Integrate(integrand, 0, pieces, pieces, 1e-12 * std::min(kBallVolume, v2), 1e-9);
  return std::clamp(volume, 0.0, std::min(kBallVolume, v2));
}

double RounderToBall(const Ellipsoid& e1, const Ellipsoid& e2, double* scale, double* det) {
  return Aspect(e2) < Aspect(e1) ? NormalisedVolume(e2, e1, scale, det)
                                 : NormalisedVolume(e1, e2, scale, det);
}

}  // namespace

double EllipsoidIntersectionVolume(const Ellipsoid& e1, const Ellipsoid& e2) {
  if (!IsValid(e1) || !IsValid(e2)) return 0;
  double scale, det;
  return RounderToBall(e1, e2, &scale, &det) * scale;
}

double EllipsoidIoU(const Ellipsoid& e1, const Ellipsoid& e2) {
  if (!IsValid(e1) || !IsValid(e2)) return 0;
  double scale, det;
  const double inter = RounderToBall(e1, e2, &scale, &det);
  const double uni = kBallVolume * (1 + det) - inter;
  return uni > 0 ? std::clamp(inter / uni, 0.0, 1.0) : 0.0;
}

}  // namespace occ
