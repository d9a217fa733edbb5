// Overlap tests that layouts use to place objects without interpenetration.
//
// Every "separated" answer is a certificate: numerical error can only make a
// test report an overlap that is not there (the safe side), never hide one.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/ellipsoid.h"

namespace occ {

// Separation factor of two ellipsoids: the factor s by which both must be
// scaled about their own centres to touch (s > 1: disjoint, s < 1: their
// interiors meet, 0 when the centres coincide). It is
//   s^2 = min_x max(q_a(x), q_b(x)) = max_{l in [0,1]} F(l),
//   F(l) = l (1 - l) d^T ((1 - l) A + l B)^-1 d,  d = c_b - c_a,
// with q the normalised radius squared and A, B the shape matrices (convex
// duality; F is concave). F is maximised by golden-section search; since
// every F(l) is a lower bound on s^2, the value returned never exceeds the
// true factor by more than rounding.
double EllipsoidSeparation(const Ellipsoid& a, const Ellipsoid& b);

// True unless the ellipsoids, both grown by the factor (1 + margin) about
// their centres, are disjoint. Bounding and inscribed spheres answer the
// easy cases before the search.
bool EllipsoidsOverlap(const Ellipsoid& a, const Ellipsoid& b, double margin = 0);

// True when the (closed) triangle meets the closed ellipsoid: exact, the
// triangle's closest point to the centre in the ellipsoid's unit-sphere
// frame (an affine map keeps incidence).
bool TriangleMeetsEllipsoid(const Ellipsoid& e, const Eigen::Vector3d& p0,
                            const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);

// Convex hull of points in the plane, counter-clockwise, without collinear
// vertices (Andrew's monotone chain). Fewer than 3 distinct points come back
// as they are (deduplicated).
std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> points);

// True when two convex polygons (counter-clockwise) are at least `gap` apart
// along one of their edge normals: sufficient for a distance >= gap, and
// exactly the disjointness test for gap = 0 (separating axis theorem).
bool PolygonsSeparated(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                       double gap);

}  // namespace occ
