// The visible pass: one coherent 16-ray packet per 4 x 4 pixels for labels
// and depth; RGB shaded from the same hits (1 sample) or from extra packets
// at sub-pixel offsets (supersampling), with optional shadow packets.
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "renderer/render_internal.h"

namespace occ {
namespace render {
namespace {

struct LightTerms {
  Eigen::Vector3f to_light = Eigen::Vector3f(0, 0, 1);  // unit
  Eigen::Vector3f color = Eigen::Vector3f::Ones();
  Eigen::Vector3f ambient = Eigen::Vector3f::Zero();
  bool shadows = false;
};

inline Eigen::Vector3f SafeNormalized(const Eigen::Vector3f& v) {
  const float n = v.norm();
  return n > 0 ? Eigen::Vector3f(v / n) : v;
}

// Surface terms of one hit, all in world coordinates.
struct SurfaceSample {
  Eigen::Vector3f albedo;
  Eigen::Vector3f ng;  // geometric normal towards the camera
  float n_dot_l = 0;   // shading normal (towards the camera) . to_light, >= 0
};

SurfaceSample ShadeHit(const SceneRef& scene, const LightTerms& light,
                       const RTCRayHit16& rh, int k) {
  const InstanceData& inst = (*scene.instances)[rh.hit.instID[0][k]];
  const ModelData& m = *(*scene.models)[inst.model];
  const unsigned prim = rh.hit.primID[k];
  const Eigen::Vector3i& tri = m.triangles[prim];
  const float b1 = rh.hit.u[k], b2 = rh.hit.v[k], b0 = 1.0f - b1 - b2;
  const Eigen::Vector3f d(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]);
  SurfaceSample s;
  s.ng = inst.normal_m2w * m.face_normals[prim];
  if (s.ng.dot(d) > 0) s.ng = -s.ng;
  Eigen::Vector3f n = s.ng;
  if (!m.normals.empty()) {
    n = SafeNormalized(inst.normal_m2w *
                       (b0 * m.normals[tri[0]] + b1 * m.normals[tri[1]] +
                        b2 * m.normals[tri[2]]));
    if (n.dot(d) > 0) n = -n;
  }
  s.n_dot_l = std::max(0.0f, n.dot(light.to_light));
  if (m.texture && !m.uvs.empty()) {
    const Eigen::Vector2f uv =
        b0 * m.uvs[tri[0]] + b1 * m.uvs[tri[1]] + b2 * m.uvs[tri[2]];
    // assimp's v runs up from the image's bottom row.
    s.albedo = m.texture->SampleRepeat(uv.x() * m.texture->width,
                                       (1.0f - uv.y()) * m.texture->height);
  } else if (!m.colors.empty()) {
    s.albedo = b0 * m.colors[tri[0]] + b1 * m.colors[tri[1]] +
               b2 * m.colors[tri[2]];
  } else {
    s.albedo = m.base_color;
  }
  return s;
}

// Shades the valid lanes of a traced packet and adds them to acc.
void ShadePacket(const SceneRef& scene, const LightTerms& light,
                 const BackgroundShader& background, const RTCRayHit16& rh,
                 const int* valid, int u0, int v0, float off_u, float off_v,
                 RTCIntersectContext* shadow_ctx, float (*acc)[3]) {
  SurfaceSample s[kPacket];
  alignas(64) int shadow_valid[kPacket];
  RTCRay16 shadow;
  bool any_shadow = false;
  for (int k = 0; k < kPacket; ++k) {
    shadow_valid[k] = 0;
    if (!valid[k]) continue;
    if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
      const Eigen::Vector3f c = background.At(
          static_cast<float>(u0 + (k & 3)) + off_u,
          static_cast<float>(v0 + (k >> 2)) + off_v);
      for (int i = 0; i < 3; ++i) acc[k][i] += c[i];
      s[k].n_dot_l = -1;  // marks background
      continue;
    }
    s[k] = ShadeHit(scene, light, rh, k);
    if (light.shadows && s[k].n_dot_l > 0) {
      const float t = rh.ray.tfar[k];
      Eigen::Vector3f p(rh.ray.org_x[k] + t * rh.ray.dir_x[k],
                        rh.ray.org_y[k] + t * rh.ray.dir_y[k],
                        rh.ray.org_z[k] + t * rh.ray.dir_z[k]);
      // Offset off the surface, scaled to the coordinates' magnitude.
      const float eps = 2e-5f * (p.cwiseAbs().maxCoeff() + t) + 1e-4f;
      p += eps * s[k].ng;
      shadow.org_x[k] = p.x();
      shadow.org_y[k] = p.y();
      shadow.org_z[k] = p.z();
      shadow.dir_x[k] = light.to_light.x();
      shadow.dir_y[k] = light.to_light.y();
      shadow.dir_z[k] = light.to_light.z();
      shadow.tnear[k] = 0.0f;
      shadow.tfar[k] = std::numeric_limits<float>::infinity();
      shadow.time[k] = 0.0f;
      shadow.mask[k] = ~0u;
      shadow.id[k] = static_cast<unsigned>(k);
      shadow.flags[k] = 0;
      shadow_valid[k] = -1;
      any_shadow = true;
    }
  }
  if (any_shadow) rtcOccluded16(shadow_valid, scene.top, shadow_ctx, &shadow);
  for (int k = 0; k < kPacket; ++k) {
    if (!valid[k] || s[k].n_dot_l < 0) continue;
    float direct = s[k].n_dot_l;
    if (shadow_valid[k] && shadow.tfar[k] < 0) direct = 0;  // blocked
    for (int i = 0; i < 3; ++i) {
      acc[k][i] +=
          s[k].albedo[i] * (light.ambient[i] + light.color[i] * direct);
    }
  }
}

inline void InitHit(RTCRayHit16* rh) {
  for (int k = 0; k < kPacket; ++k) {
    rh->hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
}

}  // namespace

void RenderVisiblePass(const SceneRef& scene, const ViewSpec& view,
                       const RayGen& rays, const BackgroundShader& background,
                       Frame* frame) {
  const int W = view.width, H = view.height;
  const int tiles_x = (W + kTile - 1) / kTile;
  const int tiles_y = (H + kTile - 1) / kTile;
  std::vector<int32_t> labels(scene.instances->size());
  for (size_t i = 0; i < labels.size(); ++i)
    labels[i] = (*scene.instances)[i].label;
  LightTerms light;
  const Eigen::Vector3f dir = view.light.direction_w.cast<float>();
  light.to_light = dir.norm() > 0 ? Eigen::Vector3f(-dir / dir.norm())
                                  : Eigen::Vector3f::Zero();
  light.color = view.light.color;
  light.ambient = view.light.ambient;
  light.shadows = view.light.cast_shadows;
  const int spp = view.want_rgb ? view.rgb_samples : 0;
  int32_t* out_label = frame->visible_label.data();
  float* out_depth = frame->depth.data();
  uint8_t* out_rgb = view.want_rgb ? frame->rgb.data() : nullptr;
  const uint8_t* srgb = SrgbTable();

  tbb::parallel_for(
      tbb::blocked_range2d<int>(0, tiles_y, 0, tiles_x),
      [&](const tbb::blocked_range2d<int>& r) {
        DenormalsOff ftz;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        RTCIntersectContext shadow_ctx;
        rtcInitIntersectContext(&shadow_ctx);
        shadow_ctx.flags = kOcclusionFlags;
        alignas(64) int valid[kPacket];
        RTCRayHit16 rh;      // the primary packet
        RTCRayHit16 sub_rh;  // supersampled RGB packets
        float acc[kPacket][3];
        for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty) {
          for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx) {
            const int tu = tx * kTile, tv = ty * kTile;
            const int tu1 = std::min(tu + kTile, W), tv1 = std::min(tv + kTile, H);
            for (int v0 = tv; v0 < tv1; v0 += kPacketSide) {
              for (int u0 = tu; u0 < tu1; u0 += kPacketSide) {
                rays.Fill(u0, v0, 0, 0, 0, 0, W, H, valid, &rh.ray);
                InitHit(&rh);
                rtcIntersect16(valid, scene.top, &ctx, &rh);
                for (int k = 0; k < kPacket; ++k) {
                  if (!valid[k]) continue;
                  const size_t px = static_cast<size_t>(v0 + (k >> 2)) * W +
                                    (u0 + (k & 3));
                  const bool hit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
                  out_label[px] = hit ? labels[rh.hit.instID[0][k]] : -1;
                  out_depth[px] = hit ? rh.ray.tfar[k] : 0.0f;
                }
                if (spp == 0) continue;
                for (int k = 0; k < kPacket; ++k)
                  acc[k][0] = acc[k][1] = acc[k][2] = 0;
                if (spp == 1) {
                  ShadePacket(scene, light, background, rh, valid, u0, v0, 0,
                              0, &shadow_ctx, acc);
                } else {
                  for (int sy = 0; sy < spp; ++sy) {
                    for (int sx = 0; sx < spp; ++sx) {
                      const float ou = (sx + 0.5f) / spp - 0.5f;
                      const float ov = (sy + 0.5f) / spp - 0.5f;
                      rays.Fill(u0, v0, ou, ov, 0, 0, W, H, valid, &sub_rh.ray);
                      InitHit(&sub_rh);
                      rtcIntersect16(valid, scene.top, &ctx, &sub_rh);
                      ShadePacket(scene, light, background, sub_rh, valid, u0,
                                  v0, ou, ov, &shadow_ctx, acc);
                    }
                  }
                }
                const float norm = 1.0f / static_cast<float>(spp * spp);
                for (int k = 0; k < kPacket; ++k) {
                  if (!valid[k]) continue;
                  const size_t px = static_cast<size_t>(v0 + (k >> 2)) * W +
                                    (u0 + (k & 3));
                  for (int i = 0; i < 3; ++i)
                    out_rgb[3 * px + i] = LinearToSrgb8(srgb, acc[k][i] * norm);
                }
              }
            }
          }
        }
      });
}

}  // namespace render
}  // namespace occ
