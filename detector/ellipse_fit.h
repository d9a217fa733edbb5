// The geometric part of ellipse-unc: an ellipse through the free silhouette
// of a visible mask that covers the whole visible region.
//
// Start: the 2D MVEE of the visible region (the hull of its edge midpoints).
// Then Levenberg-Marquardt over (cx, cy, log a, log b, theta) on
//  - the radial distances of the free boundary points to the ellipse (the
//    distance along the ray from the centre), Huber-weighted (IRLS);
//  - a one-sided penalty on region hull points outside the ellipse;
//  - a weak prior on log a, log b towards the MVEE's, so a short free arc
//    does not let the ellipse run away.
// Last, the ellipse is grown about its centre until every hull point is
// inside (ImplicitValue <= 0): it covers the visible region exactly. With
// fewer than min_free free points (or a smaller free share) the MVEE is kept.
#pragma once

#include "detector/silhouette.h"
#include "geometry/ellipse.h"

namespace occ {

struct FitOptions {
  int min_free = 8;  // free points needed to fit
  double min_free_share = 0.08;
  int max_points = 160;  // free points used (evenly subsampled)
  int iterations = 20;
  double huber_px = 1.5;
  double outside_weight = 4;  // per hull point outside
  double prior_weight = 0.5;  // pixels per unit of log-axis change, x a
};

struct EllipseFit {
  Ellipse mvee;     // of the visible region
  Ellipse ellipse;  // the fit (mvee when not fitted), covers the region
  bool fitted = false;
  double rms_px = 0;    // RMS radial distance of the free points
  double coverage = 0;  // share of 16 sectors (the fit's parametric angle)
                        // holding a free point
  int hull_points = 0;
};

EllipseFit FitVisibleEllipse(const Silhouette& s, const FitOptions& o = {});

// Radial distance of p to e: |y| (1 - 1/rho) for y = p - c, rho the
// normalised radius of p; negative inside.
double RadialDistance(const Ellipse& e, const Eigen::Vector2d& p);

}  // namespace occ
