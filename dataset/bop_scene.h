// The BOP scene files (SPEC section 3): scene_camera.json, scene_gt.json and
// scene_gt_info.json, keyed by image id ("0", "1", ...), readable by
// bop_toolkit's inout.load_scene_camera, load_scene_gt and load_json.
//
//   scene_camera.json  {"IM": {"cam_K": [9], "cam_R_w2c": [9],
//                              "cam_t_w2c": [3], "depth_scale": d}}
//   scene_gt.json      {"IM": [{"cam_R_m2c": [9], "cam_t_m2c": [3],
//                               "obj_id": id}, ...]}
//   scene_gt_info.json {"IM": [{"bbox_obj": [x,y,w,h], "bbox_visib": [..],
//                               "px_count_all": n, "px_count_valid": n,
//                               "px_count_visib": n, "visib_fract": f}, ...]}
//
// Matrices row-major, translations in mm, x_c = R x + t. A bbox with no
// pixels is [-1, -1, -1, -1] (BOP). Encode* return the file's bytes
// (kFailure on non-finite values); Decode*
// validate everything and throw occ::Error kBadInput naming the file and the
// field ("3[1].cam_t_m2c").
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "geometry/projection.h"

namespace occ {

struct ImageCamera {
  Camera camera;             // K, R_w2c, t_w2c (mm)
  double depth_scale = 0.1;  // depth_mm = png value * depth_scale
};
using SceneCamera = std::map<int, ImageCamera>;  // by im_id

struct GtPose {
  int obj_id = 1;  // BOP object ids start at 1
  Eigen::Matrix3d R_m2c = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_m2c = Eigen::Vector3d::Zero();  // mm
};
using SceneGt = std::map<int, std::vector<GtPose>>;  // by im_id

using Box = std::array<int, 4>;  // [x, y, w, h] in pixels
inline constexpr Box kNoBox = {-1, -1, -1, -1};

struct GtInfo {
  Box bbox_obj = kNoBox;       // amodal silhouette, may leave the image
  Box bbox_visib = kNoBox;     // visible pixels
  int64_t px_count_all = 0;    // whole silhouette, also outside the image
  int64_t px_count_valid = 0;  // silhouette pixels with valid depth
  int64_t px_count_visib = 0;  // visible pixels
  double visib_fract = 0;      // px_count_visib / px_count_all
};
using SceneGtInfo = std::map<int, std::vector<GtInfo>>;  // by im_id

std::string EncodeSceneCamera(const SceneCamera& cameras);
SceneCamera DecodeSceneCamera(const std::string& text, const std::string& file);

std::string EncodeSceneGt(const SceneGt& gt);
SceneGt DecodeSceneGt(const std::string& text, const std::string& file);

std::string EncodeSceneGtInfo(const SceneGtInfo& info);
SceneGtInfo DecodeSceneGtInfo(const std::string& text, const std::string& file);

// Read: ReadFileBytes + Decode, the path naming the file in errors.
SceneCamera ReadSceneCamera(const std::filesystem::path& path);
SceneGt ReadSceneGt(const std::filesystem::path& path);
SceneGtInfo ReadSceneGtInfo(const std::filesystem::path& path);

}  // namespace occ
