// Minimum-area enclosing ellipse (2D MVEE) of a planar point set, as used by
// detectors to fit an ellipse to a visible mask (the paper's Mask R-CNN+).
//
// Method: the convex hull (Andrew's monotone chain; only hull vertices can
// support the ellipse), then Khachiyan's algorithm with Todd-Yildirim away
// steps on the lifted points (p, 1) from the extreme points in u and v,
// polished every 16 steps by Newton's method on the support (tens of steps
// instead of tens of thousands on pixel masks), stopped by Khachiyan's
// certificate max_i omega_i <= 3 (1 + eps), eps from area_tol. The ellipse is
// finally rescaled about its centre so that every input point lies inside it
// (ImplicitValue <= 0 in the returned representation).
//
// Deterministic (fixed order, ties to the lowest index). Fewer than 3 points
// off one line, or non-finite coordinates, throw occ::Error (kBadInput,
// field "points").
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/ellipse.h"

namespace occ {

struct Mvee2dOptions {
  double area_tol = 1e-6;  // relative area gap to the minimum, in (0, 1]
  int max_iterations = 100000;
};

struct Mvee2dResult {
  Ellipse ellipse;  // canonical
  int hull_vertices = 0;
  int iterations = 0;
};

Mvee2dResult ComputeMvee2d(const std::vector<Eigen::Vector2d>& points,
                           const Mvee2dOptions& options = {});

// Indices of the convex hull's vertices in counter-clockwise order (in a
// y-down image: clockwise on screen), collinear points dropped; of equal
// points only the lowest index.
std::vector<int> ConvexHull2d(const std::vector<Eigen::Vector2d>& points);

}  // namespace occ
