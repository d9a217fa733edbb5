// Shading of traced packets (linear RGB; the model in renderer.h).
#pragma once

#include <embree3/rtcore.h>

#include <Eigen/Core>

#include "renderer/background.h"
#include "renderer/internal/render_internal.h"

namespace occ {
namespace render {

// The view's light, ready for shading.
struct LightTerms {
  explicit LightTerms(const Light& light);
  Eigen::Vector3f to_light;  // unit, or zero for no direct light
  Eigen::Vector3f color, ambient;
  bool shadows;
};

// Shades the valid lanes of a traced packet, whose samples lie at pixel
// positions (su[k], sv[k]), and adds their linear RGB to acc[k]. Shadow
// rays, when the light casts them, are traced with shadow_ctx.
void ShadePacket(const SceneRef& scene, const LightTerms& light, const BackgroundShader& background,
                 const RTCRayHit16& rh, const int* valid, const float* su, const float* sv,
                 RTCIntersectContext* shadow_ctx, float (*acc)[3]);

// Marks every lane missed (geomID, instID) before tracing.
inline void InitHit(RTCRayHit16* rh) {
  for (int k = 0; k < kPacket; ++k) {
    rh->hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
}

}  // namespace render
}  // namespace occ
