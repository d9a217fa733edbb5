#include "detector/image_input.h"

#include <algorithm>
#include <cstring>

#include "dataset/layout.h"
#include "dataset/png_io.h"
#include "util/error.h"

namespace occ {

ImageInput LoadImageInput(const std::filesystem::path& scene_dir,
                          const std::filesystem::path& masks_root, const SceneAnnotations& scene,
                          int scene_id, int im_id) {
  ImageInput in;
  LoadImageInput(scene_dir, masks_root, scene, scene_id, im_id, &in);
  return in;
}

void LoadImageInput(const std::filesystem::path& scene_dir, const std::filesystem::path& masks_root,
                    const SceneAnnotations& scene, int scene_id, int im_id, ImageInput* out) {
  namespace fs = std::filesystem;
  ImageInput& in = *out;
  // The image-sized buffers (depth, mask, labels) are the caller's, reused
  // from the previous image it read into *out.
  ImageGray16& depth = in.depth_file;
  ImageGray8& m = in.mask_file;
  in.masks.clear();
  in.scene_id = scene_id;
  in.im_id = im_id;
  const ImageCamera& cam = scene.camera.at(im_id);
  in.K = cam.camera.K;
  const fs::path depth_path = DepthPath(scene_dir, im_id);
  std::error_code ec;
  if (!fs::exists(depth_path, ec)) {
    // A dataset annotated from a BOP one without depth (annotate --bop).
    throw BadInput(depth_path.string(), "",
                   "missing: the mask-based detectors read the depth image (ellipse-cnn reads "
                   "the RGB images alone)");
  }
  ReadPngGray16(depth_path, &depth, &in.png);
  in.width = depth.width;
  in.height = depth.height;
  const size_t n = size_t(in.width) * in.height;
  in.depth_mm.resize(n);
  for (size_t i = 0; i < n; ++i) {
    in.depth_mm[i] = static_cast<float>(depth.data[i] * cam.depth_scale);
  }
  in.label.assign(n, -1);
  // Outside masks mirror the dataset's relative scene path.
  fs::path mask_scene = scene_dir;
  if (!masks_root.empty()) {
    mask_scene = masks_root / scene_dir.parent_path().filename() / scene_dir.filename();
  }
  const std::vector<GtPose>& gts = scene.gt.at(im_id);
  const std::vector<GtEllipse>& ids = scene.gt_ellipse.at(im_id);
  for (size_t g = 0; g < gts.size(); ++g) {
    const fs::path path = MaskVisibPath(mask_scene, im_id, static_cast<int>(g));
    if (!masks_root.empty() && !fs::exists(path)) continue;
    ReadPngGray8(path, &m, &in.png);
    if (m.width != in.width || m.height != in.height) {
      throw BadInput(path.string(), "",
                     "mask is " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                         ", depth is " + std::to_string(in.width) + "x" +
                         std::to_string(in.height));
    }
    InstanceMask im;
    im.gt_index = static_cast<int>(g);
    im.obj_id = gts[g].obj_id;
    im.inst_id = ids[g].inst_id;
    const int index = static_cast<int>(in.masks.size());
    const uint8_t* px = m.data.data();
    for (size_t i = 0; i < n; ++i) {
      // Masks are mostly empty: skip zero bytes eight at a time.
      if ((i & 7) == 0 && i + 8 <= n) {
        uint64_t word;
        std::memcpy(&word, px + i, 8);
        if (word == 0) {
          i += 7;
          continue;
        }
      }
      if (!px[i]) continue;
      const int32_t prev = in.label[i];
      // A pixel claimed twice (outside masks may overlap) stays with the
      // earlier mask; the later one does not get it.
      if (prev >= 0) continue;
      in.label[i] = index;
      im.pixels.push_back(static_cast<int>(i));
    }
    if (im.pixels.empty()) continue;
    // Pixels are ascending: the first and last give the rows, and the rows
    // advance without a division per pixel.
    im.y0 = im.pixels.front() / in.width;
    im.y1 = im.pixels.back() / in.width;
    im.x0 = in.width;
    im.x1 = -1;
    int row_start = im.y0 * in.width;
    for (int p : im.pixels) {
      while (p >= row_start + in.width) row_start += in.width;
      im.x0 = std::min(im.x0, p - row_start);
      im.x1 = std::max(im.x1, p - row_start);
    }
    in.masks.push_back(std::move(im));
  }
}

}  // namespace occ
