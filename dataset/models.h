// models/models_info.json and models/obj_NNNNNN.ply (SPEC section 3).
//
//   models_info.json {"OBJ": {"category": "cup", "diameter": d,
//                             "min_x": .., "min_y": .., "min_z": ..,
//                             "size_x": .., "size_y": .., "size_z": ..,
//                             "mvee": {"R": [9], "axes": [3],
//                             "center": [3]}}}
//   BOP fields in model coordinates (mm): diameter is the largest distance
//   between two vertices, min_* and size_* the axis-aligned box. The MVEE is
//   the model's minimum-volume enclosing ellipsoid, canonical. occbench's
//   "category" is the model's group (duck, cup, teapot, fruit, ...): what a
//   detector that sees images can tell apart (every shape variant of the
//   procedural cup has its own obj_id and the category "cup"; SPEC section 6
//   scores detections that carry a category over categories).
//
//   Reading is strict: a missing or empty category is BadInput naming the
//   model's field ("3.category") and saying that datasets generated before
//   categories existed (occbench before 2026-12-17) have none and must be
//   regenerated. Only readers that need categories read models_info.json
//   (verify; score, show and estimate for detections that carry a category),
//   so such a dataset still scores detections that carry obj_ids.
//
// PLY: binary little endian, the subset bop_toolkit's inout.load_ply reads:
// vertex "float x y z" (mm), optional "float nx ny nz", "uchar red green
// blue", "float texture_u texture_v"; face "list uchar int vertex_indices"
// (triangles); "comment TextureFile NAME" when a texture is named.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "geometry/ellipsoid.h"

namespace occ {

struct ModelInfo {
  std::string category;  // non-empty
  double diameter = 0;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();   // min_x, min_y, min_z
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // size_x, size_y, size_z
  Ellipsoid mvee;
};
using ModelsInfo = std::map<int, ModelInfo>;  // by obj_id (>= 1)

// kFailure naming the field for an empty category or a non-finite number.
std::string EncodeModelsInfo(const ModelsInfo& models);
ModelsInfo DecodeModelsInfo(const std::string& text, const std::string& file);
ModelsInfo ReadModelsInfo(const std::filesystem::path& path);

using ModelCategories = std::map<int, std::string>;  // obj_id -> category
ModelCategories CategoriesOf(const ModelsInfo& models);
// The categories of the dataset at `root` (its models/models_info.json).
ModelCategories ReadModelCategories(const std::filesystem::path& root);

// Field types follow scenes/mesh.h's TriangleMesh, so a model copies over.
struct PlyMesh {
  std::vector<Eigen::Vector3d> positions;  // mm (written as float)
  std::vector<Eigen::Vector3i> triangles;
  std::vector<Eigen::Vector3f> normals;  // per vertex, or empty
  std::vector<Eigen::Vector3f> colors;   // per vertex in [0, 1], or empty;
                                         // written as round(255 c), no gamma
  std::vector<Eigen::Vector2f> uvs;      // per vertex, or empty
  std::string texture_file;              // relative name, or empty
};

// kFailure when the optional arrays do not match the vertex count, an index
// is out of range or a value is not finite.
std::string EncodePly(const PlyMesh& mesh);

}  // namespace occ
