// A procedural leaf, the occluder of canopy layouts: an elliptic blade,
// cupped across and bent along its length, a thin closed lens (two sheets
// meeting at the rim, thickest at the middle). Millimetres; the blade lies
// along x (length) and y (width), its mid surface z = bend (2x/L)^2 +
// curl (2y/W)^2 + the thickness offset, so the tips and edges curve up.
#pragma once

#include <Eigen/Core>

#include "scenes/mesh.h"

namespace occ {

struct LeafParams {
  double length = 60, width = 30;  // blade extents (mm)
  double bend = 5;                 // rise of the tips (mm)
  double curl = 2;                 // rise of the side edges (mm)
  double thickness = 0.8;          // at the middle (mm), 0 at the rim
  int rings = 8, segments = 32;
  Eigen::Vector3f color = Eigen::Vector3f(0.18f, 0.42f, 0.12f);
};

Model MakeLeaf(const LeafParams& p = {});

}  // namespace occ
