// Reading a PLY model's vertex positions, for models that come from outside
// occbench (BOP datasets: ascii, binary_little_endian or binary_big_endian,
// with or without normals, colours, texture coordinates or extra elements).
//
// Only the "vertex" element's x, y, z are kept (any scalar type: char,
// uchar, short, ushort, int, uint, float, double and their int8 ... float64
// names); other properties and elements are skipped, lists included (a
// list property in the vertex element is refused: no BOP model has one).
// Errors are BadInput naming the file and what is wrong ("header",
// "vertex 12", "element vertex: no property z").
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <vector>

namespace occ {

std::vector<Eigen::Vector3d> ReadPlyVertices(const std::filesystem::path& path);

}  // namespace occ
