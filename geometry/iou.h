// Intersection over union of filled ellipses (2D) and ellipsoids (3D).
//
// EllipseIoU is exact up to floating point (analytic intersection area:
// boundary intersection points from a quartic, then Green's theorem over the
// elliptic arcs), well inside the 1e-4 the metrics need. EllipsoidIoU
// integrates exact ellipse-disc intersection areas over slices with adaptive
// quadrature, deterministic and accurate to well under 5e-4 absolute.
#pragma once

#include "geometry/ellipse.h"
#include "geometry/ellipsoid.h"

namespace occ {

double EllipseIntersectionArea(const Ellipse& e1, const Ellipse& e2);
double EllipseIoU(const Ellipse& e1, const Ellipse& e2);

double EllipsoidIntersectionVolume(const Ellipsoid& e1, const Ellipsoid& e2);
double EllipsoidIoU(const Ellipsoid& e1, const Ellipsoid& e2);

}  // namespace occ
