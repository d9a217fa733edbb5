// What a bundled detector sees of one image (SPEC section 1: read from disk,
// as an outside method would): the camera, the depth map and the visible
// instance masks, from the dataset's mask_visib/ or from an outside folder in
// the same naming (MASKS/SPLIT/SSSSSS/mask_visib/IIIIII_GGGGGG.png). Each mask
// keeps the obj_id and inst_id of the GT entry GGGGGG it is named after, as
// an instance segmentation's class and track id would. Amodal masks, GT
// ellipses and ellipsoids are never read here (the oracle reads them on its
// own).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dataset/png_io.h"
#include "dataset/scene_io.h"

namespace occ {

struct InstanceMask {
  int gt_index = 0;  // GGGGGG
  int obj_id = 0;
  int inst_id = 0;
  std::vector<int> pixels;               // v * width + u, ascending
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // bounding pixels (inclusive)
  // BOP's bbox_visib of the mask: [x0, y0, x1 - x0, y1 - y0].
  Eigen::Vector4d Box() const { return {double(x0), double(y0), double(x1 - x0), double(y1 - y0)}; }
};

struct ImageInput {
  int scene_id = 0, im_id = 0;
  int width = 0, height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::vector<float> depth_mm;      // 0 where there is no depth
  std::vector<int32_t> label;       // index into masks, -1 for none
  std::vector<InstanceMask> masks;  // non-empty masks, by gt_index
  // The files as read: scratch that a loop reusing this ImageInput reuses too
  // (at 640x480 each is 0.3 to 0.6 MB; fresh ones cost page faults).
  ImageGray16 depth_file;
  ImageGray8 mask_file;
  PngScratch png;
};

// Loads image im_id of a scene. scene_dir is DATASET/SPLIT/SSSSSS;
// masks_root empty means the dataset's own mask_visib/. A mask file that is
// missing under an outside folder means no instance there; a pixel claimed by
// two masks stays with the lower gt_index. BadInput
// naming the file for unreadable or wrongly sized images.
ImageInput LoadImageInput(const std::filesystem::path& scene_dir,
                          const std::filesystem::path& masks_root, const SceneAnnotations& scene,
                          int scene_id, int im_id);
// The same into *in, reusing its buffers (for a loop over many images: one
// ImageInput per thread, owned by the caller).
void LoadImageInput(const std::filesystem::path& scene_dir, const std::filesystem::path& masks_root,
                    const SceneAnnotations& scene, int scene_id, int im_id, ImageInput* in);

}  // namespace occ
