#include "scenes/mesh.h"

namespace occ {

size_t Model::VertexCount() const {
  size_t n = 0;
  for (const TriangleMesh& p : parts) n += p.positions.size();
  return n;
}

size_t Model::TriangleCount() const {
  size_t n = 0;
  for (const TriangleMesh& p : parts) n += p.triangles.size();
  return n;
}

std::vector<Eigen::Vector3d> Model::AllVertices() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(VertexCount());
  for (const TriangleMesh& p : parts) out.insert(out.end(), p.positions.begin(), p.positions.end());
  return out;
}

}  // namespace occ
