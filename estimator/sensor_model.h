// The sensor models of paper eq. 9, templated on the scalar so that Ceres
// can differentiate them (the .cc files that use them include Ceres; this
// header does not). Private to estimator/.
//
// An ellipsoid (R, columns the axes; centre c; squared semi-axes ax2) seen by
// P = K [R_w2c | t_w2c] (K(2, :) = (0, 0, 1)) has the dual conic
//   C* = G diag(ax2, -1) G^T,  G = P Z = P [R c; 0 1],
// valid only when the whole ellipsoid is in front of the camera: its nearest
// depth G(2, 3) - |G(2, 0:3) .* sqrt(ax2)| must be positive (otherwise C*
// may still look like an ellipse: a phantom). Normalised by -C*(2, 2), the
// centre is -C*(0:2, 2) and the shape S = C*(0:2, 0:2) + c c^T.
#pragma once

#include <cmath>

#include "geometry/ellipse.h"
#include "geometry/offsets.h"

namespace occ::internal {

template <typename T>
struct ConicShape {
  T cx, cy;         // centre (px)
  T s00, s01, s11;  // shape matrix S (px^2)
};

// G = P [R c; 0 1] (3 x 4), R row-major (R[3 r + k] = R(r, k)), P row-major
// 3x4.
template <typename T>
void ProjectionG(const T* R, const T* c, const double* P, T G[3][4]) {
  for (int a = 0; a < 3; ++a) {
    for (int k = 0; k < 3; ++k) {
      G[a][k] = P[4 * a] * R[k] + P[4 * a + 1] * R[3 + k] + P[4 * a + 2] * R[6 + k];
    }
    G[a][3] = P[4 * a] * c[0] + P[4 * a + 1] * c[1] + P[4 * a + 2] * c[2] + P[4 * a + 3];
  }
}

// The shape from G and the squared semi-axes; false as ProjectToShape.
template <typename T>
bool ShapeFromG(const T G[3][4], const T* ax2, ConicShape<T>* out) {
  const T spread2 =
      ax2[0] * G[2][0] * G[2][0] + ax2[1] * G[2][1] * G[2][1] + ax2[2] * G[2][2] * G[2][2];
  if (!(G[2][3] > T(0)) || !(G[2][3] * G[2][3] > spread2)) return false;
  T C[3][3];
  for (int a = 0; a < 3; ++a) {
    for (int b = a; b < 3; ++b) {
      C[a][b] = ax2[0] * G[a][0] * G[b][0] + ax2[1] * G[a][1] * G[b][1] +
                ax2[2] * G[a][2] * G[b][2] - G[a][3] * G[b][3];
    }
  }
  const T k = -C[2][2];  // = near * far depth > 0
  out->cx = -C[0][2] / k;
  out->cy = -C[1][2] / k;
  out->s00 = C[0][0] / k + out->cx * out->cx;
  out->s01 = C[0][1] / k + out->cx * out->cy;
  out->s11 = C[1][1] / k + out->cy * out->cy;
  const T det = out->s00 * out->s11 - out->s01 * out->s01;
  return out->s00 > T(0) && det > T(0);
}

// R row-major (R[3 r + k] = R(r, k)), P row-major 3x4. False when the
// ellipsoid is not wholly in front of the camera or projects to no ellipse.
template <typename T>
bool ProjectToShape(const T* R, const T* c, const T* ax2, const double* P, ConicShape<T>* out) {
  T G[3][4];
  ProjectionG(R, c, P, G);
  return ShapeFromG(G, ax2, out);
}

// Ellipse parameters of a shape: a^2 >= b^2, theta in (-pi/2, pi/2]. The
// discriminant is softened by 1e-12 tr^2 so that circles stay differentiable.
template <typename T>
void ShapeToAxes(const ConicShape<T>& s, T* a2, T* b2, T* theta) {
  using std::atan2;
  using std::sqrt;
  const T tr = s.s00 + s.s11;
  const T d = s.s00 - s.s11;
  const T disc = sqrt(d * d + T(4) * s.s01 * s.s01 + T(1e-12) * tr * tr);
  *a2 = T(0.5) * (tr + disc);
  *b2 = T(0.5) * (tr - disc);
  *theta = T(0.5) * atan2(T(2) * s.s01, d);
}

// Paper eq. 1 for the projected ellipse on the detection's square Q. False
// when b^2 <= 0.
template <typename T>
bool ShapeToOffsets(const ConicShape<T>& s, const Square& q, T* off) {
  using std::log;
  using std::sqrt;
  T a2, b2, theta;
  ShapeToAxes(s, &a2, &b2, &theta);
  if (!(b2 > T(0))) return false;
  const T tr = s.s00 + s.s11;    // a^2 + b^2
  const T el = T(2) * sqrt(tr);  // E_l
  off[kDx] = (s.cx - T(q.x)) / el;
  off[kDy] = (s.cy - T(q.y)) / el;
  off[kDa] = T(0.5) * log(a2 / tr);
  off[kDb] = T(0.5) * log(b2 / tr);
  off[kDtheta] = theta / T(kPi);
  off[kDs] = log((T(q.l) / el + T(1)) / T(2));
  return true;
}

// Eq. 3 in offset units: rho(pi (g - p)) / pi, i.e. g - p shifted by a
// whole number into (-1/2, 1/2] (the same value and derivative as the
// atan2 form, without its transcendental functions).
template <typename T>
T RectifiedThetaDiff(const T& g, const T& p) {
  T d = g - p;
  while (d > T(0.5)) d -= T(1);
  while (d <= T(-0.5)) d += T(1);
  return d;
}

// The detection's Gaussian (eq. 8's N_p), precomputed.
struct DetectedGaussian {
  double mx = 0, my = 0;             // mean
  double i00 = 1, i01 = 0, i11 = 1;  // inverse covariance
  double log_det = 0;                // log det of the covariance
};
DetectedGaussian GaussianOfEllipse(const Ellipse& e);

// D_KL(N_model || N_detected) (eq. 8), in pixels: the KL divergence is
// invariant under the common normalisation by Q of eq. 4.
template <typename T>
T KlToDetection(const ConicShape<T>& s, const DetectedGaussian& p) {
  using std::log;
  const T tr = T(p.i00) * s.s00 + T(2 * p.i01) * s.s01 + T(p.i11) * s.s11;
  const T dx = T(p.mx) - s.cx, dy = T(p.my) - s.cy;
  const T maha = T(p.i00) * dx * dx + T(2 * p.i01) * dx * dy + T(p.i11) * dy * dy;
  const T det_g = s.s00 * s.s11 - s.s01 * s.s01;
  return T(0.5) * (tr + maha - T(2) + T(p.log_det) - log(det_g));
}

// The same projection in double with its derivatives with respect to the
// refinement's nine parameters (angle-axis rotation, centre, log semi-axes):
// dR[j] = dR / d aa_j (row-major), d ax2_k / d log a_k = 2 ax2_k. J's rows
// are cx, cy, s00, s01, s11. The values are ProjectToShape's, bit for bit;
// false where it is false. Derivation: C = G diag(ax2, -1) G^T with
// G = P [R c; 0 1], so dC = X + X^T with X = (P3 dR_j) diag(ax2) (P3 R)^T for
// a rotation parameter, -(p_j g3^T + g3 p_j^T) for the centre (p_j column j
// of P, g3 = G's last column) and 2 ax2_k g_k g_k^T for log a_k; then the
// quotient rule through the normalisation by -C(2, 2).
inline bool ProjectToShapeWithJacobian(const double* R, const double (*dR)[9], const double* c,
                                       const double* ax2, const double* P, ConicShape<double>* out,
                                       double J[5][9]) {
  double G[3][4];
  ProjectionG(R, c, P, G);
  if (!ShapeFromG(G, ax2, out)) return false;
  // The entries of C that the shape reads, in the order 00, 01, 11, 02, 12,
  // 22 (dC below); of C itself only C(2, 2) is needed again.
  constexpr int kA[6] = {0, 0, 1, 0, 1, 2}, kB[6] = {0, 1, 1, 2, 2, 2};
  const double C22 = ax2[0] * G[2][0] * G[2][0] + ax2[1] * G[2][1] * G[2][1] +
                     ax2[2] * G[2][2] * G[2][2] - G[2][3] * G[2][3];
  double dC[9][6];
  for (int j = 0; j < 3; ++j) {
    double X[3][3];
    for (int a = 0; a < 3; ++a) {
      double H[3];
      for (int k = 0; k < 3; ++k) {
        H[k] = P[4 * a] * dR[j][k] + P[4 * a + 1] * dR[j][3 + k] + P[4 * a + 2] * dR[j][6 + k];
      }
      for (int b = 0; b < 3; ++b) {
        X[a][b] = H[0] * ax2[0] * G[b][0] + H[1] * ax2[1] * G[b][1] + H[2] * ax2[2] * G[b][2];
      }
    }
    for (int e = 0; e < 6; ++e) dC[j][e] = X[kA[e]][kB[e]] + X[kB[e]][kA[e]];
    for (int e = 0; e < 6; ++e) {
      const int a = kA[e], b = kB[e];
      dC[3 + j][e] = -(P[4 * a + j] * G[b][3] + G[a][3] * P[4 * b + j]);
      dC[6 + j][e] = 2 * ax2[j] * G[a][j] * G[b][j];
    }
  }
  const double q = C22;  // C(2, 2) = -k
  const double cx = out->cx, cy = out->cy;
  const double t00 = out->s00 - cx * cx, t01 = out->s01 - cx * cy, t11 = out->s11 - cy * cy;
  for (int p = 0; p < 9; ++p) {
    const double* d = dC[p];
    const double dq = d[5];
    const double dcx = (d[3] - cx * dq) / q;
    const double dcy = (d[4] - cy * dq) / q;
    J[0][p] = dcx;
    J[1][p] = dcy;
    J[2][p] = (-d[0] - t00 * dq) / q + 2 * cx * dcx;
    J[3][p] = (-d[1] - t01 * dq) / q + dcx * cy + cx * dcy;
    J[4][p] = (-d[2] - t11 * dq) / q + 2 * cy * dcy;
  }
  return true;
}

// d offsets / d (cx, cy, s00, s01, s11) of ShapeToOffsets, at a shape where
// it is true (rows in offset order: dx, dy, da, db, dtheta, ds).
inline void OffsetsJacobian(const ConicShape<double>& s, const Square& q, double D[6][5]) {
  const double tr = s.s00 + s.s11;
  const double d = s.s00 - s.s11;
  const double disc = std::sqrt(d * d + 4 * s.s01 * s.s01 + 1e-12 * tr * tr);
  const double a2 = 0.5 * (tr + disc), b2 = 0.5 * (tr - disc);
  const double el = 2 * std::sqrt(tr);
  // Partials of tr, disc and atan2(2 s01, d) with respect to s00, s01, s11.
  const double dtr[3] = {1, 0, 1};
  const double ddisc[3] = {(d + 1e-12 * tr) / disc, 4 * s.s01 / disc, (-d + 1e-12 * tr) / disc};
  const double r2 = d * d + 4 * s.s01 * s.s01;
  const double datan[3] = {-2 * s.s01 / r2, 2 * d / r2, 2 * s.s01 / r2};
  const double ox = (s.cx - q.x) / el, oy = (s.cy - q.y) / el;
  const double ratio = q.l / el;
  for (int r = 0; r < 6; ++r) D[r][0] = D[r][1] = 0;
  D[kDx][0] = 1 / el;
  D[kDy][1] = 1 / el;
  for (int m = 0; m < 3; ++m) {
    const double del_over_el = dtr[m] / (2 * tr);  // d el / el
    D[kDx][2 + m] = -ox * del_over_el;
    D[kDy][2 + m] = -oy * del_over_el;
    D[kDa][2 + m] = 0.5 * (0.5 * (dtr[m] + ddisc[m]) / a2 - dtr[m] / tr);
    D[kDb][2 + m] = 0.5 * (0.5 * (dtr[m] - ddisc[m]) / b2 - dtr[m] / tr);
    D[kDtheta][2 + m] = 0.5 * datan[m] / kPi;
    D[kDs][2 + m] = -ratio * del_over_el / (ratio + 1);
  }
}

// d KlToDetection / d (cx, cy, s00, s01, s11).
inline void KlGradient(const ConicShape<double>& s, const DetectedGaussian& p, double g[5]) {
  const double dx = p.mx - s.cx, dy = p.my - s.cy;
  const double det_g = s.s00 * s.s11 - s.s01 * s.s01;
  g[0] = -(p.i00 * dx + p.i01 * dy);
  g[1] = -(p.i01 * dx + p.i11 * dy);
  g[2] = 0.5 * (p.i00 - s.s11 / det_g);
  g[3] = p.i01 + s.s01 / det_g;
  g[4] = 0.5 * (p.i11 - s.s00 / det_g);
}

}  // namespace occ::internal
