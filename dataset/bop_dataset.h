// The dataset-level files bop_toolkit's scripts read besides the scene files
// (dataset/bop_scene.h) and models/ (dataset/models.h):
//
//   camera.json              {"cx": c, "cy": c, "depth_scale": d, "fx": f,
//                             "fy": f, "height": h, "width": w}
//     The dataset's camera, as inout.load_cam_params reads it: K = [fx, 0,
//     cx; 0, fy, cy; 0, 0, 1] (pixels, pixel centres at integers), the image
//     size in pixels (integers), depth_mm = png value * depth_scale. Per
//     image, scene_camera.json is authoritative (BOP); occbench gives every
//     image this camera's K and depth_scale.
//   test_targets_bop19.json  [{"im_id": i, "inst_count": n, "obj_id": o,
//                              "scene_id": s}, ...]
//     BOP19's evaluation targets, for split "test" only: one entry per
//     (scene, image, object) with at least one GT of visib_fract >= 0.1
//     (bop_toolkit's visib_gt_min), n = the number of such GTs; sorted by
//     scene_id, im_id, obj_id.
//   models_eval/             every file of models/ again, the same bytes
//     (BOP ships remeshed models for evaluation there; ours are the meshes
//     as rendered). Hard links where the file system allows, else copies.
//
// Written in bop_toolkit's save_json layout (json_util.h: one member or
// element per line, keys sorted). Encode* refuse non-finite values
// (kFailure); Decode* validate everything and throw occ::Error kBadInput
// naming the file and the field ("3.inst_count").
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "dataset/bop_scene.h"

namespace occ {

struct CameraInfo {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
  int width = 0, height = 0;              // pixels
  double depth_scale = 0.1;               // mm per depth PNG unit
};

// fx, fy, cx, cy from a pinhole K (its skew is not kept: callers use K with
// zero skew, as camera.json cannot hold one).
CameraInfo CameraInfoFromK(const Eigen::Matrix3d& K, int width, int height, double depth_scale);
Eigen::Matrix3d CameraInfoK(const CameraInfo& c);

std::string EncodeCameraInfo(const CameraInfo& c);
// fx, fy, depth_scale > 0; cx, cy finite; width, height integers >= 1.
CameraInfo DecodeCameraInfo(const std::string& text, const std::string& file);

// BOP19's minimum visible fraction of a GT that makes it a target.
inline constexpr double kBop19VisibGtMin = 0.1;

struct TestTarget {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 1;
  int inst_count = 1;

  auto Key() const { return std::make_tuple(scene_id, im_id, obj_id); }
  bool operator==(const TestTarget& o) const {
    return Key() == o.Key() && inst_count == o.inst_count;
  }
};

// A scene's targets in bop_toolkit's order (enumerate_test_targets.py): by
// im_id, and within an image the obj_ids in the order of their first GT
// with visib_fract >= 0.1 in scene_gt.json. scene_gt.json gives each GT's
// obj_id, scene_gt_info.json (the same image ids, the same entry counts;
// kFailure naming the image otherwise) its visib_fract.
std::vector<TestTarget> SceneTestTargets(int scene_id, const SceneGt& gt, const SceneGtInfo& info);

// Sorts by (scene_id, im_id), stable (an image's targets keep their order);
// kFailure for one (scene_id, im_id, obj_id) twice or an inst_count < 1.
std::string EncodeTestTargets(std::vector<TestTarget> targets);
// In file order (the order is verify's to check).
std::vector<TestTarget> DecodeTestTargets(const std::string& text, const std::string& file);

// root/models_eval/NAME for every file root/models/NAME (LinkOrCopyFile);
// creates the folder. kFailure naming the file on error.
void WriteModelsEval(const std::filesystem::path& root);

}  // namespace occ
