// Intersection over union of filled ellipses (2D) and ellipsoids (3D).
//
// EllipseIntersectionArea is analytic: the rounder ellipse is mapped to the
// unit circle, the boundary crossings are the real roots of a quartic
// (isolated between the roots of its derivatives, then Newton), and the
// area is the polygon of the crossings plus circular and elliptic segments.
// Exact up to rounding (inside proven quadrature brackets of width down to
// 1e-12 relative in tests); about a microsecond per crossing pair, far less
// for pairs that are clearly disjoint or nested. Tangent, identical, tiny
// against huge and very thin ellipses are handled.
//
// EllipsoidIntersectionVolume maps the rounder ellipsoid to the unit ball,
// decides nested and disjoint pairs exactly (the result is then exact), and
// otherwise integrates the exact areas of the slices (ellipse against disc)
// over the z-range of the intersection, split at the kinks where slices turn
// from crossing to nested, by adaptive Gauss-Kronrod quadrature: relative
// error about 1e-9 (IoU within about 1e-8 absolute), deterministic, a few
// hundred microseconds per overlapping pair.
//
// Inputs need not be canonical: any a, b > 0 and any theta for ellipses, and
// any positive axes with an invertible R for ellipsoids (the ellipsoid is
// {center + R diag(axes) u : |u| <= 1}). A non-finite field or an axis <= 0
// gives 0, for the area, the volume and the IoU alike.
#pragma once

#include "geometry/ellipse.h"
#include "geometry/ellipsoid.h"

namespace occ {

double EllipseIntersectionArea(const Ellipse& e1, const Ellipse& e2);
double EllipseIoU(const Ellipse& e1, const Ellipse& e2);

double EllipsoidIntersectionVolume(const Ellipsoid& e1, const Ellipsoid& e2);
double EllipsoidIoU(const Ellipsoid& e1, const Ellipsoid& e2);

}  // namespace occ
