// Per-view annotations of the annotated instances, from a rendered Frame:
// BOP pose, counts and boxes, the GT ellipse with its visible square Q, and
// the image-size masks that are written as mask/ and mask_visib/.
//
// Boxes follow bop_toolkit's calc_2d_bbox: [x, y, w, h] with (x, y) the
// top-left pixel and w = x_max - x_min (pixel centres, so a box spans from
// the first to the last pixel centre and Q = [x + w/2, y + h/2,
// sqrt(w^2 + h^2)] is exact in occbench's pixel-centre coordinates).
// bbox_obj is the box of the whole amodal silhouette, which may leave the
// image. A region with no pixel is [-1, -1, -1, -1]; Q and s are null then,
// and also when the visible region is a single pixel (Ql = 0).
#pragma once

#include <cstdint>
#include <vector>

#include "dataset/bop_scene.h"
#include "dataset/ellipse_gt.h"
#include "geometry/projection.h"
#include "renderer/renderer.h"

namespace occ {

struct AnnotatedInstance {
  int inst_id = 0;
  int obj_id = 1;
  Eigen::Matrix3d R_m2w = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_m2w = Eigen::Vector3d::Zero();
  Ellipsoid mvee_w;
};

struct ViewAnnotation {
  std::vector<GtPose> poses;
  std::vector<GtInfo> infos;
  std::vector<GtEllipse> ellipses;
  // Image-size masks per GT (1 inside): amodal and visible.
  std::vector<std::vector<uint8_t>> masks, masks_visib;
};

// The GT ellipse of one instance in one view, as generate and annotate
// write it: the projected MVEE when it projects to an ellipse, Q from
// bbox_visib (when it has one) and the ellipse's visibility scale on Q.
GtEllipse MakeGtEllipse(int inst_id, double visib_fract, const Projection& projection,
                        const Box& bbox_visib);

// One entry per instance, in the order given (inst_id order).
ViewAnnotation AnnotateView(const Frame& frame, const Camera& camera,
                            const std::vector<AnnotatedInstance>& instances);

// Visibility of each instance only (no masks kept): visib_fract per
// instance and whether it has a GT ellipse. For view selection.
struct InstanceVisibility {
  double visib_fract = 0;
  int64_t px_count_visib = 0;
  bool has_ellipse = false;
};
std::vector<InstanceVisibility> MeasureVisibility(const Frame& frame, const Camera& camera,
                                                  const std::vector<AnnotatedInstance>& instances);

}  // namespace occ
