// Procedural models of our own: fruit (an apple-like body of revolution with
// dimples at stem and calyx, slightly asymmetric) and a cup (a thick-walled
// body of revolution with a closed bottom and a handle). Units: millimetres,
// +z up, the base at z = 0 (fruit: the calyx), centred on the z axis.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "scenes/mesh.h"

namespace occ {

struct FruitParams {
  double radius = 40;         // equatorial radius (mm)
  double height_ratio = 0.9;  // height / diameter
  double dimple = 0.15;       // depth of the stem and calyx dimples (fraction)
  double lobes = 0.03;        // amplitude of the 5-fold lobing (fraction)
  double tilt = 0.05;         // asymmetry along +x (fraction)
  int rings = 32, segments = 48;
};

struct CupParams {
  double radius_top = 40, radius_bottom = 30, height = 95;  // outer (mm)
  double wall = 3, bottom = 5;                              // thickness (mm)
  double handle_radius = 22, handle_thickness = 5;          // 0 for none
  int segments = 64;
};

// A model of one part, mesh with smooth normals (SmoothNormals) and base
// colour `color`, its source "procedural:NAME".
Model ProceduralModel(TriangleMesh mesh, const Eigen::Vector3f& color, const std::string& name);

Model MakeFruit(const FruitParams& p = {});
Model MakeCup(const CupParams& p = {});

}  // namespace occ
