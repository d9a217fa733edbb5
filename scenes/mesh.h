// Triangle meshes as occbench uses them: positions in the model's own units
// (after node transforms), triangles, optional normals, UVs and colours.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace occ {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<Eigen::Vector3f> normals;  // per vertex, empty if none
  std::vector<Eigen::Vector2f> uvs;      // per vertex, empty if none
  std::vector<Eigen::Vector3f> colors;   // per vertex (linear RGB), empty if none
  Eigen::Vector3f base_color = Eigen::Vector3f(0.7f, 0.7f, 0.7f);
  std::string texture_path;  // diffuse texture, empty if none
};

// A model file as loaded: one TriangleMesh per (assimp mesh, node instance).
struct Model {
  std::string source;  // the file it came from
  std::vector<TriangleMesh> parts;

  size_t VertexCount() const;
  size_t TriangleCount() const;
  // Every vertex of every part, in model coordinates.
  std::vector<Eigen::Vector3d> AllVertices() const;
};

// Sets m->normals to per-vertex normals from the area-weighted face normals
// (+z for a vertex of no area).
void SmoothNormals(TriangleMesh* m);

}  // namespace occ
