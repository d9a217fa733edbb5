// The visible pass: one coherent 16-ray packet per 4 x 4 pixels for labels,
// depth and the RGB of the pixel centre; then, when supersampling, edge
// pixels (a different instance, a miss or a depth jump next to them) are
// shaded again from rgb_samples^2 sub-pixel samples, packed 16 to a packet.
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "renderer/internal/render_internal.h"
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
                        for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx)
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
void EdgeRow(const int32_t* inst, const float* depth, int W, int H, int v, int u0, int u1,
             uint8_t* out) {
  const size_t row = static_cast<size_t>(v) * W;
  const int32_t* ic = inst + row;
  const int32_t* iu = v > 0 ? ic - W : ic;
  const int32_t* id = v + 1 < H ? ic + W : ic;
  const float* dc = depth + row;
  const float* du = v > 0 ? dc - W : dc;
  const float* dd = v + 1 < H ? dc + W : dc;
  auto jump = [](float a, float b) { return std::abs(a - b) > kDepthEdge * std::min(a, b); };
  auto flag = [&](int u, int l, int r) {
    const int32_t a = ic[u];
    const float d = dc[u];
    const bool other = (ic[l] != a) | (ic[r] != a) | (iu[u] != a) | (id[u] != a);
    const bool jumps =
        (jump(d, dc[l]) | jump(d, dc[r]) | jump(d, du[u]) | jump(d, dd[u])) & (a >= 0);
    return static_cast<uint8_t>(other | jumps);
  };
  // The image's first and last columns clamp their neighbours; the columns
  // between (a loop the compiler vectorises) need no clamping.
  const int lo = std::max(u0, 1), hi = std::min(u1, W - 1);
  for (int u = u0; u < std::min(lo, u1); ++u)
    out[u - u0] = flag(u, u > 0 ? u - 1 : u, u + 1 < W ? u + 1 : u);
  for (int u = lo; u < hi; ++u) out[u - u0] = flag(u, u - 1, u + 1);
  for (int u = std::max(hi, lo); u < u1; ++u)
    out[u - u0] = flag(u, u > 0 ? u - 1 : u, u + 1 < W ? u + 1 : u);
}

// Edge pixels of one tile, shaded from spp x spp samples each.
void AntialiasTile(const SceneRef& scene, const ViewSpec& view, const RayGen& rays,
                   const BackgroundShader& background, const LightTerms& light, const int32_t* inst,
                   int tu, int tv, Frame* frame) {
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
    ShadePacket(scene, light, background, rh, valid, su, sv, &shadow_ctx, lane_acc);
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
      frame->rgb[3 * static_cast<size_t>(edges[e]) + i] = LinearToSrgb8(srgb, acc[e][i] * norm);
}

}  // namespace

void RenderVisiblePass(const SceneRef& scene, const ViewSpec& view, const RayGen& rays,
                       const BackgroundShader& background, const PixelBox& region,
                       int32_t* instance_scratch, Frame* frame) {
  const int W = view.width, H = view.height;
  std::vector<int32_t> labels(scene.instances->size());
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = (*scene.instances)[i].label;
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

  const int32_t* label_of = labels.data();
  ForTiles(region, [&](int tu, int tv) {
    // Locals: the stores below through int and float pointers would
    // otherwise make the compiler reload every captured value per lane.
    int32_t* const o_label = out_label;
    float* const o_depth = out_depth;
    uint8_t* const o_rgb = out_rgb;
    int32_t* const o_inst = antialias ? instance_scratch : nullptr;
    const int32_t* const lab = label_of;
    const int width = W;
    const uint8_t* const table = srgb;
    RTCIntersectContext ctx, shadow_ctx;
    InitContexts(&ctx, &shadow_ctx);
    alignas(64) int valid[kPacket];
    RTCRayHit16 rh;
    float su[kPacket], sv[kPacket], acc[kPacket][3];
    const int tu1 = std::min(tu + kTile, W), tv1 = std::min(tv + kTile, H);
    for (int v0 = tv; v0 < tv1; v0 += kPacketSide) {
      for (int u0 = tu; u0 < tu1; u0 += kPacketSide) {
        rays.Fill(u0, v0, 0, 0, region.x0, region.y0, region.w, region.h, valid, &rh.ray);
        InitHit(&rh);
        rtcIntersect16(valid, scene.top, &ctx, &rh);
        // Lanes are 4 x 4 pixels, row by row; invalid ones lie past the
        // region's right or bottom side.
        for (int r = 0; r < kPacketSide; ++r) {
          const size_t row = static_cast<size_t>(v0 + r) * width + u0;
          for (int c = 0; c < kPacketSide; ++c) {
            const int k = r * kPacketSide + c;
            if (!valid[k]) continue;
            const unsigned inst = rh.hit.instID[0][k];
            const bool hit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
            o_label[row + c] = hit ? lab[inst] : -1;
            o_depth[row + c] = hit ? rh.ray.tfar[k] : 0.0f;
            if (o_inst) o_inst[row + c] = hit ? static_cast<int32_t>(inst) : -1;
          }
        }
        if (!rgb) continue;
        for (int k = 0; k < kPacket; ++k) {
          su[k] = static_cast<float>(u0 + (k & 3));
          sv[k] = static_cast<float>(v0 + (k >> 2));
          acc[k][0] = acc[k][1] = acc[k][2] = 0;
        }
        ShadePacket(scene, light, background, rh, valid, su, sv, &shadow_ctx, acc);
        for (int r = 0; r < kPacketSide; ++r) {
          uint8_t* const o = o_rgb + 3 * (static_cast<size_t>(v0 + r) * width + u0);
          for (int c = 0; c < kPacketSide; ++c) {
            const int k = r * kPacketSide + c;
            if (!valid[k]) continue;
            for (int i = 0; i < 3; ++i) o[3 * c + i] = LinearToSrgb8(table, acc[k][i]);
          }
        }
      }
    }
  });
  // Edges read their neighbours' ids and depths: after the whole first pass.
  if (antialias) {
    ForTiles(region, [&](int tu, int tv) {
      AntialiasTile(scene, view, rays, background, light, instance_scratch, tu, tv, frame);
    });
  }
}

}  // namespace render
}  // namespace occ
