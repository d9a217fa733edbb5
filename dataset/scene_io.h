// One scene folder's annotation files together, written and read as a unit
// and checked against each other:
//  - scene_camera, scene_gt, scene_gt_info and scene_gt_ellipse list the
//    same image ids;
//  - for each image, scene_gt, scene_gt_info and scene_gt_ellipse have the
//    same number of entries (entry g describes GT g, mask ..._GGGGGG.png);
//  - every inst_id indexes scene_gt_ellipsoid.json and its obj_id equals the
//    obj_id of the scene_gt entry at the same position.
// The image files themselves are checked by verify (masks against counts).
#pragma once

#include <filesystem>

#include "dataset/bop_scene.h"
#include "dataset/ellipse_gt.h"

namespace occ {

struct SceneAnnotations {
  SceneCamera camera;
  SceneGt gt;
  SceneGtInfo gt_info;
  SceneGtEllipse gt_ellipse;
  SceneGtEllipsoid ellipsoids;
};

// BadInput naming the file and field of the first disagreement; scene_dir
// only names the files.
void CheckSceneConsistency(const SceneAnnotations& scene, const std::filesystem::path& scene_dir);

// Checks consistency (as a kFailure: the writer's inputs are ours), then
// writes the five JSON files into scene_dir (WriteFile: no rename).
void WriteSceneAnnotations(const std::filesystem::path& scene_dir, const SceneAnnotations& scene);

// Reads, validates and cross-checks the five files.
SceneAnnotations ReadSceneAnnotations(const std::filesystem::path& scene_dir);

}  // namespace occ
