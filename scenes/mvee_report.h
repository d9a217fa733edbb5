// `occbench mvee`: the minimum-volume enclosing ellipsoid (geometry/mvee.h) of
// a mesh file's vertices, as text or JSON, and the table of every bundled
// model (bundled_models.h) with its compute time.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>

#include "geometry/mvee.h"

namespace occ {

struct MeshMvee {
  std::string file;
  size_t vertices = 0;    // all vertices of the file's parts
  int hull_vertices = 0;  // of the convex hull (ConvexHullVertices)
  MveeResult mvee;
};

// Any mesh assimp reads; an error names the file.
MeshMvee MveeOfMeshFile(const std::string& path);

// "file:", "vertices:", "center:", "axes:", "R:" (three rows) and "volume:"
// lines.
std::string FormatMeshMvee(const MeshMvee& m);

// {"file", "vertices", "hull_vertices", "center", "axes", "R" (row-major),
// "volume", "volume_gap"}, indented by 2, with a final newline.
std::string MeshMveeJson(const MeshMvee& m);

// The table of the bundled models, a line each as it is computed (vertices,
// hull vertices, semi-axes, volume and milliseconds), the files read from
// `models_dir` (the procedural models built).
void PrintBundledMveeTable(const std::string& models_dir, std::ostream& out);

}  // namespace occ
