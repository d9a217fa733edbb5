// The footprint of a mesh seen from above (+z): convex polygons whose union
// covers the x, y of every vertex. One polygon per connected component of
// the triangles (a component lies in the prism over its polygon, so two
// upright objects whose polygons are pairwise disjoint do not meet), the
// pieces merged greedily (least added area first) down to max_pieces. A cup
// comes out as body and handle, so neighbours may come close to the handle.
// Bounded work: a mesh of more than 256 components (loose triangles, scans,
// CAD assemblies) has them grouped first by a 12 x 12 grid over its bounding
// box (the hull of each cell's pieces), then merged greedily as above.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "scenes/mesh.h"

namespace occ {

using Polygon = std::vector<Eigen::Vector2d>;  // convex, counter-clockwise

std::vector<Polygon> FootprintPieces(const TriangleMesh& mesh, int max_pieces);

double PolygonArea(const Polygon& p);

}  // namespace occ
