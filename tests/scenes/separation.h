// Test-only: ellipsoid separation by the algebraic condition of Wang, Wang
// and Kim, "An algebraic condition for the separation of two ellipsoids"
// (CAGD 2001), independent of the golden-section search in scenes/collision.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "geometry/ellipsoid.h"

namespace occ {
namespace testing_separation {

inline double Eval(const std::vector<double>& c,
                   double x) {  // ascending powers
  double v = 0;
  for (size_t k = c.size(); k-- > 0;) v = v * x + c[k];
  return v;
}

// Real roots of the polynomial in (lo, hi) where it changes sign: the
// derivative's roots split the interval into monotone pieces, each bisected.
inline std::vector<double> SignChangeRoots(const std::vector<double>& c, double lo, double hi) {
  if (c.size() < 2) return {};
  std::vector<double> d;
  for (size_t k = 1; k < c.size(); ++k) d.push_back(k * c[k]);
  std::vector<double> cuts = {lo};
  for (double x : SignChangeRoots(d, lo, hi)) cuts.push_back(x);
  cuts.push_back(hi);
  std::vector<double> roots;
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    double a = cuts[i], b = cuts[i + 1];
    const double fa = Eval(c, a), fb = Eval(c, b);
    if (fa == 0 || fb == 0 || (fa < 0) == (fb < 0)) continue;
    for (int it = 0; it < 200; ++it) {
      const double m = 0.5 * (a + b);
      ((Eval(c, m) < 0) == (fa < 0) ? a : b) = m;
    }
    roots.push_back(0.5 * (a + b));
  }
  return roots;
}

// Wang, Wang and Kim (2001): two ellipsoids are separated iff
// det(l A + B) = 0 has two distinct positive roots (A, B their quadrics,
// negative inside). Its roots are the eigenvalues of M = -A^-1 B; the
// characteristic polynomial comes from Faddeev-LeVerrier, its positive roots
// from sign changes (a double root, a tangency, counts as none).
inline bool AlgebraicallySeparated(const Ellipsoid& a, const Ellipsoid& b) {
  const Eigen::Matrix4d A = QuadricFromEllipsoid(a), B = QuadricFromEllipsoid(b);
  const Eigen::Matrix4d M = -A.fullPivLu().solve(B);
  std::vector<double> c(5);
  c[4] = 1;
  Eigen::Matrix4d Mk = Eigen::Matrix4d::Zero();
  for (int k = 1; k <= 4; ++k) {
    Mk = M * Mk + c[5 - k] * Eigen::Matrix4d::Identity();
    c[4 - k] = -(M * Mk).trace() / k;
  }
  double bound = 1;
  for (int k = 0; k < 4; ++k) bound = std::max(bound, 1 + std::abs(c[k]));
  return SignChangeRoots(c, 0, bound).size() >= 2;
}

}  // namespace testing_separation
using testing_separation::AlgebraicallySeparated;
}  // namespace occ
