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

// R row-major (R[3 r + k] = R(r, k)), P row-major 3x4. False when the
// ellipsoid is not wholly in front of the camera or projects to no ellipse.
template <typename T>
bool ProjectToShape(const T* R, const T* c, const T* ax2, const double* P, ConicShape<T>* out) {
  using std::sqrt;
  T G[3][4];
  for (int a = 0; a < 3; ++a) {
    for (int k = 0; k < 3; ++k) {
      G[a][k] = P[4 * a] * R[k] + P[4 * a + 1] * R[3 + k] + P[4 * a + 2] * R[6 + k];
    }
    G[a][3] = P[4 * a] * c[0] + P[4 * a + 1] * c[1] + P[4 * a + 2] * c[2] + P[4 * a + 3];
  }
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

}  // namespace occ::internal
