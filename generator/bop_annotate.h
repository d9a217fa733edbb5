// `occbench annotate --bop DIR --out OUT`: an occbench dataset (SPEC
// section 3) from a BOP dataset, which is only read.
//
// OUT holds the split's BOP files (images, depth, masks: hard links where the
// file system allows, copies otherwise; the scene JSON files rewritten with
// every camera's cam_R_w2c / cam_t_w2c), models/ (the chosen models folder's
// files, models_info.json with each model's "mvee" computed from its PLY
// vertices in mm and a "category": the source's own when it has one, else
// "obj_NNNNNN"), models_eval/ (models/ again, as SPEC section 3 has it:
// the source's remeshed models_eval/ is not carried over),
// scene_gt_ellipse.json and scene_gt_ellipsoid.json per scene, the COCO
// export, test_targets_bop19.json (split "test"), dataset.json with a
// "source" record (below) and MANIFEST.sha256, all through the DatasetWriter
// that `generate` writes with.
//
// With objects, only those obj_ids' GTs and models are kept (the others stay
// in the images as unannotated occluders; masks are renamed to the kept
// GTs' indices) and scenes without such a GT are left out. Camera
// derivation and static checks then use the kept objects only.
//
// Cameras in a world frame: cam_R_w2c / cam_t_w2c where scene_camera.json
// gives them for every image; otherwise the world is the scene's first
// image's camera, and each later image's camera is the rigid motion that
// best maps the instances seen so far (their MVEE centres, in the world) to
// this image's GTs: every GT of image i paired with an instance of the same
// obj_id proposes a camera, the proposal under which most GTs land within
// the matching radius of an instance wins (ties: the first), and the camera
// is refitted to all its matches (Kabsch on the MVEE centres with 3 or more
// matches, else the mean of the matched proposals).
//
// Instances: in image order, each GT is matched to the nearest unmatched
// instance of its obj_id whose world MVEE centre lies within the matching
// radius, a quarter of the model's diameter (two instances of one object
// cannot be closer); otherwise it starts a new instance. inst_ids count
// instances in order of first sight (image, then GT order). An instance's
// world pose is its first sighting's; its disagreement is the largest
// distance of another sighting's MVEE centre from it.
//
// Static: a scene is static when every instance's disagreement is within
// `pose_tolerance_mm` and no obj_id has more instances than the most GTs one
// image lists of it (an object that moved farther than the matching radius
// would otherwise count as a second instance). A scene that is not static
// is still annotated per image (every GT's ellipse from its own pose), but
// its "static": false in dataset.json marks it unusable for multi-view
// estimation, and `estimate` says so and leaves it out.
//
// Visibility: scene_gt_info.json's visib_fract and boxes; without that file,
// from mask/ and mask_visib/ (px_count_all counts mask/, which BOP clips to
// the image, so truncation is not counted as occlusion there); without
// either, BadInput naming scene_gt_info.json. GT ellipses from each GT's own
// pose (cam_R_m2c, cam_t_m2c) and the model's MVEE; Q and s from bbox_visib.
//
// dataset.json "source": {"kind": "bop", "name": <source folder name>,
//   "split", "models", "targets", "images", "cameras": "scene_camera" |
//   "derived" per scene, "pose_tolerance_mm", "scenes": {"SSSSSS": {"static",
//   "cameras", "instances", "worst_disagreement_mm", "note",
//   "images_without_camera": derived cameras only, images with no GT to place
//   them by (their scene_camera.json pose is the first image's, not theirs)}},
//   "visibility": "scene_gt_info" | "masks", "coco_segmentation":
//   "mask_visib" | "bbox_visib"}.
#pragma once

#include <string>

namespace occ {

struct AnnotateBopOptions {
  std::string bop;  // the BOP dataset's folder
  std::string out;
  std::string split = "test";
  std::string models = "models";   // or "models_eval"
  std::string targets;             // a test targets file: only its images
  std::vector<int> objects;        // only these obj_ids' GTs (empty: all)
  double pose_tolerance_mm = 5.0;  // static-scene check
  int threads = 0;                 // 0: all cores
  bool force = false;
  bool progress = false;
};

struct AnnotateBopSummary {
  int scenes = 0, static_scenes = 0;
  int images = 0;
  int gts = 0;
  int instances = 0;
  double worst_disagreement_mm = 0;
  double seconds = 0;
  std::string dataset_hash;
};

AnnotateBopSummary AnnotateBop(const AnnotateBopOptions& options);

}  // namespace occ
