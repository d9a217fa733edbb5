// The visible pass: one coherent 16-ray packet per 4 x 4 pixels for labels,
// depth and the RGB of the pixel centre; then, when supersampling, edge
// pixels (a different instance, a miss or a depth jump next to them) are
// shaded again from rgb_samples^2 sub-pixel samples, packed 16 to a packet.
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "renderer/render_internal.h"
#include "renderer/shade.h"

namespace occ {
namespace render {
namespace {

// Neighbours on one instance whose depths differ by more than this fraction
// are an edge (self-occlusion); a plane needs a grazing angle to get there.
constexpr float kDepthEdge = 0.02f;

// The tiles (of the image's kTile grid) that meet `region`.
template <typename Fn>
void ForTiles(const PixelBox& region, Fn&& fn) {
  const int tx0 = region.x0 / kTile, ty0 = region.y0 / kTile;
  const int tx1 = (region.x0 + region.w + kTile - 1) / kTile;
  const int ty1 = (region.y0 + region.h + kTile - 1) / kTile;
  if (region.w <= 0 || region.h <= 0) return;
  tbb::parallel_for(tbb::blocked_range2d<int>(ty0, ty1, tx0, tx1),
                    [&](const tbb::blocked_range2d<int>& r) {
                      DenormalsOff ftz;
                      for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
                        for (int tx = r.cols().begin(); tx < r.cols().end();
                             ++tx)
                          fn(tx * kTile, ty * kTile);
                    });
}

void InitContexts(RTCIntersectContext* primary, RTCIntersectContext* shadow) {
  rtcInitIntersectContext(primary);
  primary->flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcInitIntersectContext(shadow);
  shadow->flags = kOcclusionFlags;
}

// Edge flags of the pixels [u0, u1) of row v, branch-free: a 4-neighbour
// shows another instance (or a miss), or a depth jump on the same instance.
// Neighbours beyond the image are the pixel itself.
void EdgeRow(const int32_t* inst, const float* depth, int W, int H, int v,
             int u0, int u1, uint8_t* out) {
  const size_t row = static_cast<size_t>(v) * W;
  const int32_t* ic = inst + row;
  const int32_t* iu = v > 0 ? ic - W : ic;
  const int32_t* id = v + 1 < H ? ic + W : ic;
  const float* dc = depth + row;
  const float* du = v > 0 ? dc - W : dc;
  const float* dd = v + 1 < H ? dc + W : dc;
  auto jump = [](float a, float b) {
    return std::abs(a - b) > kDepthEdge * std::min(a, b);
  };
  for (int u = u0; u < u1; ++u) {
    const int l = u > 0 ? u - 1 : u, r = u + 1 < W ? u + 1 : u;
    const int32_t a = ic[u];
    const float d = dc[u];
    const bool other = (ic[l] != a) | (ic[r] != a) | (iu[u] != a) |
                       (id[u] != a);
    const bool jumps = (jump(d, dc[l]) | jump(d, dc[r]) | jump(d, du[u]) |
                        jump(d, dd[u])) &
                       (a >= 0);
    out[u - u0] = static_cast<uint8_t>(other | jumps);
  }
}

// Edge pixels of one tile, shaded from spp x spp samples each.
void AntialiasTile(const SceneRef& scene, const ViewSpec& view,
                   const RayGen& rays, const BackgroundShader& background,
                   const LightTerms& light, const int32_t* inst, int tu, int tv,
                   Frame* frame) {
  const int W = view.width, H = view.height, spp = view.rgb_samples;
  const int tu1 = std::min(tu + kTile, W), tv1 = std::min(tv + kTile, H);
  int edges[kTile * kTile];
  int n_edges = 0;
  uint8_t flags[kTile];
  for (int v = tv; v < tv1; ++v) {
    EdgeRow(inst, frame->depth.data(), W, H, v, tu, tu1, flags);
    for (int u = tu; u < tu1; ++u)
      if (flags[u - tu]) edges[n_edges++] = v * W + u;
  }
  if (n_edges == 0) return;
  RTCIntersectContext ctx, shadow_ctx;
  InitContexts(&ctx, &shadow_ctx);
  alignas(64) int valid[kPacket];
  RTCRayHit16 rh;
  float su[kPacket], sv[kPacket], lane_acc[kPacket][3];
  int lane_edge[kPacket];
  float acc[kTile * kTile][3];
  for (int e = 0; e < n_edges; ++e) acc[e][0] = acc[e][1] = acc[e][2] = 0;
  int lanes = 0;
  auto flush = [&] {
    for (int k = 0; k < kPacket; ++k) {
      valid[k] = k < lanes ? -1 : 0;
      lane_acc[k][0] = lane_acc[k][1] = lane_acc[k][2] = 0;
    }
    rays.FillPoints(su, sv, valid, &rh.ray);
    InitHit(&rh);
    rtcIntersect16(valid, scene.top, &ctx, &rh);
    ShadePacket(scene, light, background, rh, valid, su, sv, &shadow_ctx,
                lane_acc);
    for (int k = 0; k < lanes; ++k)
      for (int i = 0; i < 3; ++i) acc[lane_edge[k]][i] += lane_acc[k][i];
    lanes = 0;
  };
  for (int e = 0; e < n_edges; ++e) {
    const float u = static_cast<float>(edges[e] % W);
    const float v = static_cast<float>(edges[e] / W);
    for (int sy = 0; sy < spp; ++sy) {
      for (int sx = 0; sx < spp; ++sx) {
        su[lanes] = u + (sx + 0.5f) / spp - 0.5f;
        sv[lanes] = v + (sy + 0.5f) / spp - 0.5f;
        lane_edge[lanes] = e;
        if (++lanes == kPacket) flush();
      }
    }
  }
  if (lanes > 0) flush();
  const uint8_t* srgb = SrgbTable();
  const float norm = 1.0f / static_cast<float>(spp * spp);
  for (int e = 0; e < n_edges; ++e)
    for (int i = 0; i < 3; ++i)
      frame->rgb[3 * static_cast<size_t>(edges[e]) + i] =
          LinearToSrgb8(srgb, acc[e][i] * norm);
}

}  // namespace

void RenderVisiblePass(const SceneRef& scene, const ViewSpec& view,
                       const RayGen& rays, const BackgroundShader& background,
                       const PixelBox& region, int32_t* instance_scratch,
                       Frame* frame) {
  const int W = view.width, H = view.height;
  std::vector<int32_t> labels(scene.instances->size());
  for (size_t i = 0; i < labels.size(); ++i)
    labels[i] = (*scene.instances)[i].label;
  const LightTerms light(view.light);
  const bool rgb = view.want_rgb;
  const bool antialias = rgb && view.rgb_samples > 1;
  int32_t* out_label = frame->visible_label.data();
  float* out_depth = frame->depth.data();
  uint8_t* out_rgb = frame->rgb.data();
  const uint8_t* srgb = SrgbTable();
  if (region.x0 != 0 || region.y0 != 0 || region.w != W || region.h != H) {
    std::fill(frame->visible_label.begin(), frame->visible_label.end(), -1);
    std::fill(frame->depth.begin(), frame->depth.end(), 0.0f);
  }

  ForTiles(region, [&](int tu, int tv) {
    RTCIntersectContext ctx, shadow_ctx;
    InitContexts(&ctx, &shadow_ctx);
    alignas(64) int valid[kPacket];
    RTCRayHit16 rh;
    float su[kPacket], sv[kPacket], acc[kPacket][3];
    const int tu1 = std::min(tu + kTile, W), tv1 = std::min(tv + kTile, H);
    for (int v0 = tv; v0 < tv1; v0 += kPacketSide) {
      for (int u0 = tu; u0 < tu1; u0 += kPacketSide) {
        rays.Fill(u0, v0, 0, 0, region.x0, region.y0, region.w, region.h,
                  valid, &rh.ray);
        InitHit(&rh);
        rtcIntersect16(valid, scene.top, &ctx, &rh);
        for (int k = 0; k < kPacket; ++k) {
          if (!valid[k]) continue;
          const size_t px =
              static_cast<size_t>(v0 + (k >> 2)) * W + (u0 + (k & 3));
          const bool hit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
          out_label[px] = hit ? labels[rh.hit.instID[0][k]] : -1;
          out_depth[px] = hit ? rh.ray.tfar[k] : 0.0f;
          if (antialias)
            instance_scratch[px] =
                hit ? static_cast<int32_t>(rh.hit.instID[0][k]) : -1;
        }
        if (!rgb) continue;
        for (int k = 0; k < kPacket; ++k) {
          su[k] = static_cast<float>(u0 + (k & 3));
          sv[k] = static_cast<float>(v0 + (k >> 2));
          acc[k][0] = acc[k][1] = acc[k][2] = 0;
        }
        ShadePacket(scene, light, background, rh, valid, su, sv, &shadow_ctx,
                    acc);
        for (int k = 0; k < kPacket; ++k) {
          if (!valid[k]) continue;
          const size_t px =
              static_cast<size_t>(v0 + (k >> 2)) * W + (u0 + (k & 3));
          for (int i = 0; i < 3; ++i)
            out_rgb[3 * px + i] = LinearToSrgb8(srgb, acc[k][i]);
        }
      }
    }
  });
  // Edges read their neighbours' ids and depths: after the whole first pass.
  if (antialias) {
    ForTiles(region, [&](int tu, int tv) {
      AntialiasTile(scene, view, rays, background, light, instance_scratch, tu,
                    tv, frame);
    });
  }
}

}  // namespace render
}  // namespace occ
