#include "detector/silhouette.h"

#include <algorithm>

namespace occ {

Silhouette AnalyseSilhouette(const ImageInput& image, int mask_index, const SilhouetteOptions& o) {
  const InstanceMask& m = image.masks.at(mask_index);
  const int W = image.width, H = image.height;
  Silhouette s;
  s.area = static_cast<int>(m.pixels.size());
  std::vector<float> depths;
  depths.reserve(m.pixels.size());
  static const int kDu[4] = {1, -1, 0, 0}, kDv[4] = {0, 0, 1, -1};
  const int32_t* label = image.label.data();
  int v = 0, row_start = 0;  // pixels are ascending: rows advance, no division
  for (int p : m.pixels) {
    while (p >= row_start + W) {
      row_start += W;
      ++v;
    }
    const int u = p - row_start;
    const float d = image.depth_mm[p];
    if (d > 0) depths.push_back(d);
    // Interior pixels (most of them): all four neighbours in the image and
    // on this instance.
    if (u > 0 && u + 1 < W && v > 0 && v + 1 < H && label[p - 1] == mask_index &&
        label[p + 1] == mask_index && label[p - W] == mask_index && label[p + W] == mask_index)
      continue;
    for (int k = 0; k < 4; ++k) {
      const int nu = u + kDu[k], nv = v + kDv[k];
      const Eigen::Vector2d mid(u + 0.5 * kDu[k], v + 0.5 * kDv[k]);
      if (nu < 0 || nu >= W || nv < 0 || nv >= H) {
        s.border.push_back(mid);
        s.region_points.push_back(mid);
        continue;
      }
      if (image.label[size_t(nv) * W + nu] == mask_index) continue;
      s.region_points.push_back(mid);
      bool nearer = false;
      for (int r = 1; r <= o.reach && !nearer; ++r) {
        const int qu = u + r * kDu[k], qv = v + r * kDv[k];
        if (qu < 0 || qu >= W || qv < 0 || qv >= H) break;
        const size_t q = size_t(qv) * W + qu;
        const int32_t lab = image.label[q];
        if (lab == mask_index) break;
        const float dq = image.depth_mm[q];
        if (dq > 0 && d > 0) {
          nearer = dq < d - std::max(o.min_step_mm, o.rel_step * d);
        } else if (lab >= 0) {
          nearer = true;  // another instance with no depth to compare
        }
      }
      (nearer ? s.occluded : s.free).push_back(mid);
    }
  }
  if (!depths.empty()) {
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
    s.median_depth_mm = depths[depths.size() / 2];
  }
  return s;
}

double FreeBoundaryScore(const Silhouette& s) {
  return (static_cast<double>(s.free.size()) + 1) / (s.edges() + 2);
}

}  // namespace occ
