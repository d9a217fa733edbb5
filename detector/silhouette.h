// The boundary of a visible mask, split by what lies across it:
//  - free: the object's own silhouette against background or something
//    farther (the ellipse's boundary should pass here);
//  - occluded: a nearer surface (another instance or any occluder, told by
//    depth: nearer by more than max(min_step_mm, rel_step * depth)), or a
//    pixel of another instance's mask without depth; the object goes on
//    behind it;
//  - border: the image edge; the object may go on outside the image.
// Boundary points are the midpoints of the pixel edges between a mask pixel
// and a 4-neighbour outside the mask (pixel centres at integers), so a free
// point lies on the silhouette to half a pixel. The visible region is
// bounded by all the edge midpoints (the best estimate of where the
// silhouette passes between an inside and an outside pixel centre): an
// ellipse covering the visible region must contain them.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "detector/image_input.h"

namespace occ {

enum class EdgeKind { kFree = 0, kOccluded = 1, kBorder = 2 };

struct SilhouetteOptions {
  double min_step_mm = 4;  // depth step that makes a neighbour nearer
  double rel_step = 0.01;  // ... relative to the pixel's depth
  int reach = 2;           // neighbours looked at along each edge normal
};

struct Silhouette {
  std::vector<Eigen::Vector2d> free, occluded, border;  // edge midpoints
  std::vector<Eigen::Vector2d> region_points;           // all edge midpoints
  int area = 0;                                         // mask pixels
  double median_depth_mm = 0;                           // of the mask pixels with depth; 0 if none
  int edges() const { return static_cast<int>(free.size() + occluded.size() + border.size()); }
};

Silhouette AnalyseSilhouette(const ImageInput& image, int mask_index,
                             const SilhouetteOptions& options = {});

// The confidence of the bbox and maskfit detectors: the share of the
// boundary that is the object's own silhouette, (free + 1) / (edges + 2),
// in (0, 1). An unoccluded object inside the image scores near 1, one cut
// by nearer surfaces or the image border lower (its visible part says less
// of the whole object, so its box or ellipse is less likely right), and a
// small mask, with few edges, is drawn towards 1/2. It uses only what the
// detector sees (the mask, depth, the other masks); deterministic.
double FreeBoundaryScore(const Silhouette& s);

}  // namespace occ
