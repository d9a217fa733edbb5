// Reading a BOP dataset as BOP's own tools write it (bop_toolkit's
// inout.load_scene_camera, load_scene_gt, load_json), for `occbench annotate`.
// Nothing here writes.
//
// Lenient where real datasets differ from occbench's own files:
// scene_camera.json may lack cam_R_w2c / cam_t_w2c (LM-O, IC-BIN) and
// depth_scale; rotations are accepted with R^T R = I to 1e-3 (BOP stores
// 6 to 8 digits) and projected onto SO(3); images are rgb/ (PNG or JPEG) or
// gray/ (ITODD); depth/ and the masks may be missing; scene_gt_info.json
// may be missing (visibility is then computed from the masks). Everything
// that cannot be used is a BadInput naming the file and the field.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dataset/bop_dataset.h"
#include "dataset/bop_scene.h"

namespace occ {

struct BopImage {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  double depth_scale = 1.0;  // BOP's default when absent
  bool has_pose = false;     // cam_R_w2c and cam_t_w2c given
  Eigen::Matrix3d R_w2c = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_w2c = Eigen::Vector3d::Zero();
  std::string image;          // "rgb/000000.png", "gray/000000.tif", ... (scene-relative)
  std::string depth;          // "depth/000000.png" or "" when missing
  int width = 0, height = 0;  // of the image file
  std::vector<GtPose> gts;
  // Per GT, scene-relative paths or "" when missing, and the GT's index in
  // the source's scene_gt.json.
  std::vector<std::string> masks, masks_visib;
  std::vector<int> source_gt;
};

struct BopScene {
  int scene_id = 0;
  std::filesystem::path dir;
  std::map<int, BopImage> images;      // by im_id
  std::optional<SceneGtInfo> gt_info;  // scene_gt_info.json when present
};

struct BopModel {
  int obj_id = 1;
  std::filesystem::path ply;
  std::vector<Eigen::Vector3d> vertices;  // mm, as in the file
  std::string category;                   // models_info.json's "category" when present
  // models_info.json's diameter, min_x.. and size_x.. when present (else
  // diameter 0: computed from the vertices).
  double diameter = 0;
  bool has_extent = false;
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), size = Eigen::Vector3d::Zero();
};

struct BopSource {
  std::filesystem::path root;
  std::string split;
  std::filesystem::path models_dir;
  std::vector<BopModel> models;      // by obj_id
  std::optional<CameraInfo> camera;  // ROOT/camera.json when present
  std::vector<BopScene> scenes;      // by scene_id
};

// Reads the split's scene files, the image sizes (from the image headers)
// and the models' vertices. `images`: when not empty, only these
// (scene_id, im_id) pairs (from a test targets file). Threads: TBB's.
BopSource ReadBopSource(const std::filesystem::path& root, const std::string& split,
                        const std::string& models_folder,
                        const std::vector<std::pair<int, int>>& images = {});

}  // namespace occ
