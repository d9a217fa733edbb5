// `occbench verify`: a whole dataset checked against its manifest, the file
// formats of SPEC section 3 and its own masks, every problem collected (not
// only the first).
//
// What is checked:
//  - MANIFEST.sha256: its format (ParseManifest's, plus sorted bytewise, no
//    path twice, lowercase hex), every listed file present with that hash and
//    no file on disk that it does not list (manifest.h's VerifyManifest).
//  - dataset.json, models/models_info.json and each scene's five JSON files:
//    decoded by the dataset/ readers (field names, types, sizes and ranges;
//    one problem per file, the reader's first), members that the format does
//    not define, and the cross-file rules of scene_io.h (same image ids,
//    entry counts, inst_ids into scene_gt_ellipsoid.json with their obj_ids),
//    obj_ids present in models_info.json with a models/obj_NNNNNN.ply, every
//    model with a non-empty category (models.h: a dataset from before
//    categories is told to regenerate).
//  - The figures against each other: the GT ellipse against the projection
//    of the instance's ellipsoid (null exactly when it is not wholly in front
//    of the camera), Q and s against bbox_visib and the ellipse,
//    scene_gt_ellipse's visib_fract against scene_gt_info's, the pose in
//    scene_gt.json against the world ellipsoid (the model's MVEE centre
//    carried by cam_R_m2c, cam_t_m2c lands on the ellipsoid's centre seen
//    from the camera).
//  - The images: rgb/ and depth/ per image, mask/ and mask_visib/ per GT,
//    decodable, of the dataset's size (depth 16-bit), masks only 0 or 255;
//    px_count_visib = set pixels of mask_visib, px_count_valid = set pixels
//    of mask (the amodal silhouette inside the image, as generator/annotate.cc
//    counts it), px_count_all >= px_count_valid and equal to it when bbox_obj
//    lies inside the image (px_count_all counts the silhouette outside the
//    image too: truncation counts as occlusion), bbox_visib = the box of
//    mask_visib, the box of mask inside bbox_obj (equal to it when bbox_obj
//    lies inside the image), mask_visib inside mask, visib_fract =
//    px_count_visib / px_count_all; and no other file in a scene folder.
//  - The dataset-level BOP files (dataset/bop_dataset.h): camera.json
//    decoded (field names and types: fx, fy, cx, cy, depth_scale numbers,
//    width and height integers; no other member), its size that of
//    dataset.json, its K and depth_scale every image's (scene_camera.json);
//    models_eval/ holding exactly the files of models/, regular files (no
//    symbolic links) with the same bytes; test_targets_bop19.json present
//    exactly when the split is "test", sorted, and its entries those that
//    scene_gt.json and scene_gt_info.json give (one per scene, image and
//    obj_id with a GT of visib_fract >= 0.1, inst_count their number).
//  - coco/instances_SPLIT.json, where present (an occbench extension): one
//    image per image of the split (id, file_name, size), one annotation per
//    GT with visible pixels (category_id = obj_id, area and the RLE's set
//    pixels = px_count_visib, bbox = bbox_visib in whole pixels), one
//    category per model (id = obj_id, supercategory = the model's category
//    in models_info.json).
//
// Images are checked in parallel (TBB); the report's order never depends on
// the thread count.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "dataset/models.h"
#include "dataset/scene_io.h"

namespace occ {

struct VerifyProblem {
  std::string file;     // path of the file at fault
  std::string field;    // e.g. "3[1].px_count_visib"; may be empty
  std::string message;  // "expected ..., found ..."
};

struct VerifyReport {
  std::vector<VerifyProblem> problems;
  int64_t files = 0;   // files listed in the manifest
  int64_t scenes = 0;  // scene folders read
  int64_t images = 0;  // images whose files were checked
  int64_t masks = 0;   // mask pairs checked against scene_gt_info.json

  bool ok() const { return problems.empty(); }
  // "ok: 8 images in 1 scenes, 32 masks, 54 files match the manifest" or one
  // line per problem ("FILE: field 'F': MESSAGE"), at most max_lines, then
  // "... and N more problems" and a count.
  std::string Summary(size_t max_lines = 20) const;
};

// BadInput only when dir is not a folder; everything else is a problem in
// the report. threads: 0 for all cores.
VerifyReport VerifyDataset(const std::filesystem::path& dir, int threads = 0);

// VerifyDataset's check of coco/instances_SPLIT.json (dataset/verify_coco.cc)
// against the scenes that read cleanly; nothing when the file is absent.
// With `models` (models_info.json when it read), its categories too: one per
// obj_id, supercategory the model's category.
void VerifyCocoExport(const std::filesystem::path& dir, const std::string& split,
                      const std::map<int, SceneAnnotations>& scenes, std::pair<int, int> size,
                      std::vector<VerifyProblem>& problems, const ModelsInfo* models = nullptr);

// VerifyDataset's check of camera.json, models_eval/ and
// test_targets_bop19.json (dataset/verify_bop.cc). The images' cameras and
// the test targets are compared with `scenes` (those that read cleanly); the
// targets only when all_scenes (every scene read cleanly).
void VerifyBopFiles(const std::filesystem::path& dir, const std::string& split,
                    const std::map<int, SceneAnnotations>& scenes, bool all_scenes,
                    std::pair<int, int> size, std::vector<VerifyProblem>& problems);

}  // namespace occ
