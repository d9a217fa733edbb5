#include "scenes/mesh.h"

#include <Eigen/Geometry>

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

void SmoothNormals(TriangleMesh* m) {
  std::vector<Eigen::Vector3d> acc(m->positions.size(), Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& t : m->triangles) {
    const Eigen::Vector3d n =
        (m->positions[t[1]] - m->positions[t[0]]).cross(m->positions[t[2]] - m->positions[t[0]]);
    for (int j = 0; j < 3; ++j) acc[t[j]] += n;
  }
  m->normals.resize(acc.size());
  for (size_t i = 0; i < acc.size(); ++i) {
    const double len = acc[i].norm();
    m->normals[i] =
        (len > 0 ? Eigen::Vector3d(acc[i] / len) : Eigen::Vector3d::UnitZ()).cast<float>();
  }
}

}  // namespace occ
