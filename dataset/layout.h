// The dataset layout of SPEC section 3 (BOP-compatible), as paths.
//
//   DATASET/dataset.json, MANIFEST.sha256, models/models_info.json,
//   models/obj_NNNNNN.ply, models_eval/ (the same files as models/),
//   camera.json, test_targets_bop19.json (split "test" only),
//   coco/instances_SPLIT.json,
//   SPLIT/SSSSSS/{rgb,depth}/IIIIII.png,
//   SPLIT/SSSSSS/{mask,mask_visib}/IIIIII_GGGGGG.png,
//   SPLIT/SSSSSS/scene_{camera,gt,gt_info,gt_ellipse,gt_ellipsoid}.json
//
// Ids are zero-padded to 6 digits as in BOP. GGGGGG is the index of the GT in
// the image's list in scene_gt.json (not the inst_id). Passing an empty root
// gives paths relative to the dataset root (for COCO file names); use
// generic_string() for '/'-separated text.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace occ {

inline constexpr char kDatasetJsonName[] = "dataset.json";
inline constexpr char kManifestName[] = "MANIFEST.sha256";
inline constexpr char kModelsDirName[] = "models";
inline constexpr char kModelsInfoName[] = "models_info.json";
inline constexpr char kModelsEvalDirName[] = "models_eval";
inline constexpr char kCameraJsonName[] = "camera.json";
inline constexpr char kTestTargetsName[] = "test_targets_bop19.json";
// The split for which test_targets_bop19.json is written (BOP's name).
inline constexpr char kTestSplitName[] = "test";
inline constexpr char kCocoDirName[] = "coco";
inline constexpr char kSceneCameraName[] = "scene_camera.json";
inline constexpr char kSceneGtName[] = "scene_gt.json";
inline constexpr char kSceneGtInfoName[] = "scene_gt_info.json";
inline constexpr char kSceneGtEllipseName[] = "scene_gt_ellipse.json";
inline constexpr char kSceneGtEllipsoidName[] = "scene_gt_ellipsoid.json";

// "000042"; wider ids keep all their digits, as Python's "{:06d}".
std::string Pad6(int64_t id);

// DATASET/SPLIT/SSSSSS
std::filesystem::path SceneDir(const std::filesystem::path& root, const std::string& split,
                               int scene_id);

// Files inside a scene folder.
std::filesystem::path RgbPath(const std::filesystem::path& scene_dir, int im_id);
std::filesystem::path DepthPath(const std::filesystem::path& scene_dir, int im_id);
std::filesystem::path MaskPath(const std::filesystem::path& scene_dir, int im_id, int gt_index);
std::filesystem::path MaskVisibPath(const std::filesystem::path& scene_dir, int im_id,
                                    int gt_index);

// Creates scene_dir and its rgb, depth, mask and mask_visib folders
// (kFailure naming the folder on error).
void CreateSceneFolders(const std::filesystem::path& scene_dir);

// Top-level files.
std::filesystem::path ModelsInfoPath(const std::filesystem::path& root);
std::filesystem::path ModelPlyPath(const std::filesystem::path& root, int obj_id);
std::filesystem::path CocoInstancesPath(const std::filesystem::path& root,
                                        const std::string& split);

}  // namespace occ
