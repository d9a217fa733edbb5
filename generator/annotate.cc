#include "generator/annotate.h"

#include <algorithm>
#include <cmath>

#include "geometry/offsets.h"

namespace occ {
namespace {

struct BoxAccumulator {
  int x0 = INT32_MAX, y0 = INT32_MAX, x1 = INT32_MIN, y1 = INT32_MIN;
  void Add(int x, int y) {
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  }
  Box Get() const {
    if (x0 > x1) return kNoBox;
    return {x0, y0, x1 - x0, y1 - y0};
  }
};

const AmodalMask* FindAmodal(const Frame& frame, int label) {
  for (const AmodalMask& m : frame.amodal)
    if (m.label == label) return &m;
  return nullptr;
}

}  // namespace

GtEllipse MakeGtEllipse(int inst_id, double visib_fract, const Projection& projection,
                        const Box& bbox_visib) {
  GtEllipse e;
  e.inst_id = inst_id;
  e.visib_fract = visib_fract;
  if (projection.status == ProjectionStatus::kEllipse) e.ellipse = projection.ellipse;
  if (bbox_visib != kNoBox) {
    const Box& b = bbox_visib;
    const Square q = SquareFromBox(Eigen::Vector4d(b[0], b[1], b[2], b[3]));
    if (q.l > 0) {
      e.q = q;
      if (e.ellipse) e.s = VisibilityScale(*e.ellipse, q);
    }
  }
  return e;
}

ViewAnnotation AnnotateView(const Frame& frame, const Camera& camera,
                            const std::vector<AnnotatedInstance>& instances) {
  ViewAnnotation out;
  const int W = frame.width, H = frame.height;
  const size_t n = instances.size();
  out.masks.assign(n, std::vector<uint8_t>(size_t(W) * H, 0));
  out.masks_visib.assign(n, std::vector<uint8_t>(size_t(W) * H, 0));
  std::vector<BoxAccumulator> visib_box(n);
  std::vector<int64_t> visib_count(n, 0);
  // Labels are inst_ids; map them to positions in `instances`.
  int max_label = -1;
  for (const AnnotatedInstance& a : instances) max_label = std::max(max_label, a.inst_id);
  std::vector<int> pos(max_label + 1, -1);
  for (size_t g = 0; g < n; ++g) pos[instances[g].inst_id] = static_cast<int>(g);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const int32_t label = frame.visible_label[size_t(v) * W + u];
      if (label < 0 || label > max_label || pos[label] < 0) continue;
      const int g = pos[label];
      out.masks_visib[g][size_t(v) * W + u] = 1;
      visib_box[g].Add(u, v);
      ++visib_count[g];
    }
  }
  for (size_t g = 0; g < n; ++g) {
    const AnnotatedInstance& a = instances[g];
    GtPose pose;
    pose.obj_id = a.obj_id;
    pose.R_m2c = camera.R_w2c * a.R_m2w;
    pose.t_m2c = camera.R_w2c * a.t_m2w + camera.t_w2c;
    out.poses.push_back(pose);

    GtInfo info;
    BoxAccumulator obj_box;
    int64_t valid = 0;
    if (const AmodalMask* m = FindAmodal(frame, a.inst_id)) {
      info.px_count_all = m->px_count_all;
      for (int y = 0; y < m->h; ++y) {
        for (int x = 0; x < m->w; ++x) {
          if (!m->mask[size_t(y) * m->w + x]) continue;
          const int u = m->x0 + x, v = m->y0 + y;
          obj_box.Add(u, v);
          if (u >= 0 && u < W && v >= 0 && v < H) {
            out.masks[g][size_t(v) * W + u] = 1;
            ++valid;
          }
        }
      }
    }
    info.bbox_obj = obj_box.Get();
    info.bbox_visib = visib_box[g].Get();
    info.px_count_valid = valid;
    info.px_count_visib = visib_count[g];
    info.visib_fract =
        info.px_count_all > 0 ? double(info.px_count_visib) / info.px_count_all : 0.0;
    out.infos.push_back(info);

    out.ellipses.push_back(MakeGtEllipse(a.inst_id, info.visib_fract,
                                         ProjectEllipsoid(a.mvee_w, camera), info.bbox_visib));
  }
  return out;
}

std::vector<InstanceVisibility> MeasureVisibility(const Frame& frame, const Camera& camera,
                                                  const std::vector<AnnotatedInstance>& instances) {
  int max_label = -1;
  for (const AnnotatedInstance& a : instances) max_label = std::max(max_label, a.inst_id);
  std::vector<int64_t> visible(max_label + 1, 0);
  for (int32_t label : frame.visible_label)
    if (label >= 0 && label <= max_label) ++visible[label];
  std::vector<InstanceVisibility> out;
  for (const AnnotatedInstance& a : instances) {
    InstanceVisibility v;
    v.px_count_visib = visible[a.inst_id];
    const AmodalMask* m = FindAmodal(frame, a.inst_id);
    if (m != nullptr && m->px_count_all > 0)
      v.visib_fract = double(v.px_count_visib) / m->px_count_all;
    v.has_ellipse = ProjectEllipsoid(a.mvee_w, camera).status == ProjectionStatus::kEllipse;
    out.push_back(v);
  }
  return out;
}

}  // namespace occ
