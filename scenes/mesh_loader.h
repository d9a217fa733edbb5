// Loading meshes with assimp: any format assimp reads, all meshes of the
// file, node transforms applied (a mesh referenced by several nodes appears
// once per node). Bad files throw occ::Error (kBadInput) naming the file and
// what assimp said; files with no triangle geometry are bad input too.
#pragma once

#include <string>

#include "scenes/mesh.h"

namespace occ {

Model LoadModel(const std::string& path);

}  // namespace occ
