// A small reader of the binary little-endian PLY files occbench writes
// (float x y z [+ other float/uchar vertex properties], list uchar int
// faces), written for tests, independently of dataset/models.cc.
#pragma once

#include <Eigen/Core>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace occ::test {

struct PlyModel {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3i> triangles;
};

inline PlyModel ReadPly(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + path.string());
  std::string line;
  size_t n_vertices = 0, n_faces = 0, stride = 0;
  int x_at = -1;
  bool in_vertex = false;
  while (std::getline(f, line)) {
    std::istringstream ss(line);
    std::string w;
    ss >> w;
    if (w == "element") {
      std::string kind;
      size_t n;
      ss >> kind >> n;
      in_vertex = kind == "vertex";
      (in_vertex ? n_vertices : n_faces) = n;
    } else if (w == "property" && in_vertex) {
      std::string type, name;
      ss >> type >> name;
      if (name == "x") x_at = static_cast<int>(stride);
      stride += type == "float" ? 4 : type == "uchar" ? 1 : type == "double" ? 8 : 0;
    } else if (w == "end_header") {
      break;
    }
  }
  if (x_at < 0) throw std::runtime_error("no x property in " + path.string());
  PlyModel m;
  std::vector<char> buf(stride);
  for (size_t i = 0; i < n_vertices; ++i) {
    f.read(buf.data(), stride);
    float xyz[3];
    std::memcpy(xyz, buf.data() + x_at, sizeof xyz);
    m.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
  }
  for (size_t i = 0; i < n_faces; ++i) {
    unsigned char count = 0;
    f.read(reinterpret_cast<char*>(&count), 1);
    std::vector<int32_t> idx(count);
    f.read(reinterpret_cast<char*>(idx.data()), 4 * count);
    for (int k = 1; k + 1 < count; ++k) m.triangles.emplace_back(idx[0], idx[k], idx[k + 1]);
  }
  if (!f) throw std::runtime_error("truncated " + path.string());
  return m;
}

}  // namespace occ::test
