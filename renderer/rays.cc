// Camera ray generation and the floating-point mode of render threads.
#include <xmmintrin.h>

#include <Eigen/Dense>
#include <limits>

#include "renderer/internal/render_internal.h"

namespace occ {
namespace render {
namespace {

// Lane k of *ray: from the camera centre along the ray through the
// normalised image point (x, y) (direction R_w2c^T (x, y, 1)); tnear 0, tfar
// infinity, mask ~0, id k.
inline void SetLane(const RayGen& g, int k, float x, float y, RTCRay16* ray) {
  ray->org_x[k] = g.org[0];
  ray->org_y[k] = g.org[1];
  ray->org_z[k] = g.org[2];
  ray->dir_x[k] = g.col[0][0] * x + g.col[1][0] * y + g.col[2][0];
  ray->dir_y[k] = g.col[0][1] * x + g.col[1][1] * y + g.col[2][1];
  ray->dir_z[k] = g.col[0][2] * x + g.col[1][2] * y + g.col[2][2];
  ray->tnear[k] = 0.0f;
  ray->tfar[k] = std::numeric_limits<float>::infinity();
  ray->time[k] = 0.0f;
  ray->mask[k] = ~0u;
  ray->id[k] = static_cast<unsigned>(k);
  ray->flags[k] = 0;
}

}  // namespace

RayGen::RayGen(const Camera& camera) {
  const Eigen::Matrix3d& K = camera.K;
  const Eigen::Matrix3d Rt = camera.R_w2c.transpose();
  const Eigen::Vector3d c = camera.Centre();
  for (int i = 0; i < 3; ++i) {
    org[i] = static_cast<float>(c[i]);
    for (int j = 0; j < 3; ++j) col[j][i] = static_cast<float>(Rt(i, j));
  }
  cx = static_cast<float>(K(0, 2));
  cy = static_cast<float>(K(1, 2));
  inv_fx = static_cast<float>(1.0 / K(0, 0));
  inv_fy = static_cast<float>(1.0 / K(1, 1));
  skew_over_fx = static_cast<float>(K(0, 1) / K(0, 0));
}

void RayGen::Fill(int u0, int v0, float off_u, float off_v, int rx0, int ry0, int w_lim, int h_lim,
                  int* valid, RTCRay16* ray) const {
  for (int k = 0; k < kPacket; ++k) {
    const int pu = u0 + (k & 3), pv = v0 + (k >> 2);
    valid[k] = (pu - rx0 < w_lim && pv - ry0 < h_lim) ? -1 : 0;
    const float y = (static_cast<float>(pv) - cy + off_v) * inv_fy;
    const float x = (static_cast<float>(pu) - cx + off_u) * inv_fx - skew_over_fx * y;
    SetLane(*this, k, x, y, ray);
  }
}

void RayGen::FillPoints(const float* u, const float* v, const int* valid, RTCRay16* ray) const {
  for (int k = 0; k < kPacket; ++k) {
    // Invalid lanes get the ray through the principal point: finite values.
    const float pu = valid[k] ? u[k] : cx, pv = valid[k] ? v[k] : cy;
    const float y = (pv - cy) * inv_fy;
    const float x = (pu - cx) * inv_fx - skew_over_fx * y;
    SetLane(*this, k, x, y, ray);
  }
}

// MXCSR bits: flush-to-zero (15) and denormals-are-zero (6).
DenormalsOff::DenormalsOff() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040u); }

DenormalsOff::~DenormalsOff() { _mm_setcsr(saved_); }

}  // namespace render
}  // namespace occ
