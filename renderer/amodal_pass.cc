// The amodal pass: each labelled instance traced alone (its one-instance
// scene) with occlusion packets, one ray per pixel centre of the image grid,
// over the pixel box of its projected bound ellipse grown by one pixel.
// Pixels outside that grown ellipse are not traced (the silhouette of a mesh
// lies inside the projection of any ellipsoid enclosing it), nor are pixels
// where the visible pass saw the instance (they are in the silhouette).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "geometry/projection.h"
#include "renderer/internal/render_internal.h"

namespace occ {
namespace render {
namespace {

struct Job {
  int instance = 0;
  // Grown ellipse as a quadratic form in (u - cx, v - cy): inside when
  // qa du^2 + 2 qb du dv + qc dv^2 <= 1. Unused when !use_ellipse.
  bool use_ellipse = false;
  double cx = 0, cy = 0, qa = 0, qb = 0, qc = 0;
};

struct TileRef {
  int job;
  int u0, v0;
  int64_t visible = 0;    // pixels set from the visible labels
  int64_t traced_in = 0;  // pixels set by a ray
};

// Sets the region of *mask and the job's ellipse from the instance's bound.
void PlanRegion(const InstanceData& inst, const ViewSpec& view, Job* job, AmodalMask* mask) {
  const int W = view.width, H = view.height;
  mask->x0 = 0;
  mask->y0 = 0;
  mask->w = W;
  mask->h = H;
  mask->complete = false;
  const BoundRegion region = ProjectBound(inst, view.camera);
  if (region.kind == BoundRegion::Kind::kBehind) {
    mask->w = mask->h = 0;
    mask->complete = true;
    return;
  }
  if (region.kind != BoundRegion::Kind::kEllipse) return;
  const Ellipse& e = region.grown;
  const double u_lo = region.u_lo, u_hi = region.u_hi;
  const double v_lo = region.v_lo, v_hi = region.v_hi;
  // Clip to the image grown by its size on every side (at most 9 images of
  // rays): beyond, the mask is marked incomplete.
  const double clip_u0 = -W, clip_u1 = 2.0 * W - 1;
  const double clip_v0 = -H, clip_v1 = 2.0 * H - 1;
  const double cu0 = std::max(u_lo, clip_u0), cu1 = std::min(u_hi, clip_u1);
  const double cv0 = std::max(v_lo, clip_v0), cv1 = std::min(v_hi, clip_v1);
  bool complete = cu0 == u_lo && cu1 == u_hi && cv0 == v_lo && cv1 == v_hi;
  if (cu1 < cu0 || cv1 < cv0) {
    mask->w = mask->h = 0;
    mask->complete = complete;
    return;
  }
  mask->x0 = static_cast<int>(cu0);
  mask->y0 = static_cast<int>(cv0);
  mask->w = static_cast<int>(cu1 - cu0) + 1;
  mask->h = static_cast<int>(cv1 - cv0) + 1;
  mask->complete = complete;
  const Eigen::Matrix2d S_inv = ShapeMatrix(e).inverse();
  job->use_ellipse = true;
  job->cx = e.cx;
  job->cy = e.cy;
  job->qa = S_inv(0, 0);
  job->qb = S_inv(0, 1);
  job->qc = S_inv(1, 1);
}

// Traces one tile of a mask region. Pixels where the instance is visible
// are in the silhouette already and get no ray.
void TraceTile(const SceneRef& scene, const RayGen& rays, const Job& job, const Frame& frame,
               RTCIntersectContext* ctx, TileRef* tile, AmodalMask* m) {
  const RTCScene alone = (*scene.instances)[job.instance].alone;
  alignas(64) int valid[kPacket];
  RTCRay16 ray;
  const int u_end = std::min(tile->u0 + kTile, m->x0 + m->w);
  const int v_end = std::min(tile->v0 + kTile, m->y0 + m->h);
  for (int v0 = tile->v0; v0 < v_end; v0 += kPacketSide) {
    for (int u0 = tile->u0; u0 < u_end; u0 += kPacketSide) {
      rays.Fill(u0, v0, 0, 0, m->x0, m->y0, m->w, m->h, valid, &ray);
      bool any = false;
      for (int k = 0; k < kPacket; ++k) {
        if (!valid[k]) continue;
        const int u = u0 + (k & 3), v = v0 + (k >> 2);
        if (u >= 0 && u < frame.width && v >= 0 && v < frame.height &&
            frame.visible_label[static_cast<size_t>(v) * frame.width + u] == m->label) {
          m->mask[static_cast<size_t>(v - m->y0) * m->w + (u - m->x0)] = 1;
          ++tile->visible;
          valid[k] = 0;
          continue;
        }
        if (job.use_ellipse) {
          const double du = u - job.cx, dv = v - job.cy;
          const double q = job.qa * du * du + 2 * job.qb * du * dv + job.qc * dv * dv;
          if (q > 1.0) {
            valid[k] = 0;
            continue;
          }
        }
        any = true;
      }
      if (!any) continue;
      rtcOccluded16(valid, alone, ctx, &ray);
      for (int k = 0; k < kPacket; ++k) {
        if (!valid[k] || !(ray.tfar[k] < 0)) continue;  // -inf when occluded
        const int u = u0 + (k & 3), v = v0 + (k >> 2);
        m->mask[static_cast<size_t>(v - m->y0) * m->w + (u - m->x0)] = 1;
        ++tile->traced_in;
      }
    }
  }
}

}  // namespace

BoundRegion ProjectBound(const InstanceData& inst, const Camera& camera) {
  BoundRegion r;
  if (!inst.bound) return r;
  const Projection proj = ProjectEllipsoid(*inst.bound, camera);
  if (proj.status == ProjectionStatus::kBehindCamera) {
    r.kind = BoundRegion::Kind::kBehind;
    return r;
  }
  if (proj.status != ProjectionStatus::kEllipse || !proj.ellipse) return r;
  r.grown = *proj.ellipse;
  r.grown.a += 1.0;
  r.grown.b += 1.0;
  const Eigen::Vector4d box = BoundingBox(r.grown);
  if (!box.allFinite()) return r;
  r.kind = BoundRegion::Kind::kEllipse;
  r.u_lo = std::ceil(box[0]);
  r.u_hi = std::floor(box[0] + box[2]);
  r.v_lo = std::ceil(box[1]);
  r.v_hi = std::floor(box[1] + box[3]);
  return r;
}

void RenderAmodalPass(const SceneRef& scene, const ViewSpec& view, const RayGen& rays,
                      Frame* frame) {
  const std::vector<InstanceData>& instances = *scene.instances;
  std::vector<Job> jobs;
  for (size_t i = 0; i < instances.size(); ++i) {
    if (instances[i].label < 0) continue;
    Job job;
    job.instance = static_cast<int>(i);
    jobs.push_back(job);
  }
  // Masks are reused in place (their buffers keep their capacity).
  frame->amodal.resize(jobs.size());
  for (size_t j = 0; j < jobs.size(); ++j) {
    const InstanceData& inst = instances[jobs[j].instance];
    AmodalMask& mask = frame->amodal[j];
    mask.label = inst.label;
    PlanRegion(inst, view, &jobs[j], &mask);
    mask.mask.assign(static_cast<size_t>(mask.w) * mask.h, 0);
  }
  std::vector<TileRef> tiles;
  for (size_t j = 0; j < jobs.size(); ++j) {
    const AmodalMask& m = frame->amodal[j];
    for (int v = m.y0; v < m.y0 + m.h; v += kTile)
      for (int u = m.x0; u < m.x0 + m.w; u += kTile) tiles.push_back({static_cast<int>(j), u, v});
  }
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, tiles.size()), [&](const tbb::blocked_range<size_t>& r) {
        DenormalsOff ftz;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        // Not the coherent flag: see kOcclusionFlags.
        ctx.flags = kOcclusionFlags;
        for (size_t t = r.begin(); t < r.end(); ++t) {
          TileRef& tile = tiles[t];
          TraceTile(scene, rays, jobs[tile.job], *frame, &ctx, &tile, &frame->amodal[tile.job]);
        }
      });
  std::vector<int64_t> visible_in_region(jobs.size(), 0);
  for (AmodalMask& m : frame->amodal) m.px_count_all = 0;
  for (const TileRef& tile : tiles) {
    frame->amodal[tile.job].px_count_all += tile.visible + tile.traced_in;
    visible_in_region[tile.job] += tile.visible;
  }
  // A visible pixel outside its region means the bound did not enclose the
  // instance: its mask cannot hold the whole silhouette.
  std::unordered_map<int, int> index_of_label;
  for (size_t j = 0; j < frame->amodal.size(); ++j)
    index_of_label[frame->amodal[j].label] = static_cast<int>(j);
  std::vector<int64_t> visible(jobs.size(), 0);
  int last_label = -1, last_index = -1;
  for (const int32_t label : frame->visible_label) {
    if (label < 0) continue;
    if (label != last_label) {
      last_label = label;
      last_index = index_of_label.at(label);
    }
    ++visible[last_index];
  }
  for (size_t j = 0; j < jobs.size(); ++j)
    if (visible[j] != visible_in_region[j]) frame->amodal[j].complete = false;
}

}  // namespace render
}  // namespace occ
