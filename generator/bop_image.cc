// What one image of a BOP scene contributes to `annotate --bop`'s output:
// its camera, visibility (scene_gt_info.json or the masks), GT ellipses and
// COCO annotations (generator/bop_annotate.h).
#include <algorithm>
#include <cstdint>
#include <string>

#include "dataset/bop_dataset.h"
#include "dataset/layout.h"
#include "dataset/png_io.h"
#include "generator/annotate.h"
#include "generator/internal/bop_annotate_internal.h"
#include "geometry/projection.h"
#include "util/error.h"

namespace occ::bop_annotate {

namespace fs = std::filesystem;

namespace {

// Pixel-centre box [x, y, x_max - x, y_max - y] of a mask, or kNoBox.
Box MaskBox(const ImageGray8& m, int64_t* count) {
  int x0 = INT32_MAX, y0 = INT32_MAX, x1 = -1, y1 = -1;
  int64_t n = 0;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x)
      if (m.data[size_t(y) * m.width + x]) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
        ++n;
      }
  *count = n;
  if (x1 < 0) return kNoBox;
  return {x0, y0, x1 - x0, y1 - y0};
}

// EncodeRle of a mask whose set pixels all lie in box (BOP's pixel-centre
// [x, y, w, h]): the same counts, scanning only the box's columns and rows.
Rle EncodeRleInBox(const ImageGray8& m, const Box& box) {
  const int W = m.width, H = m.height;
  const int x0 = std::max(box[0], 0), x1 = std::min(box[0] + box[2], W - 1);
  const int y0 = std::max(box[1], 0), y1 = std::min(box[1] + box[3], H - 1);
  Rle rle{H, W, {}};
  uint8_t previous = 0;
  uint64_t run = uint64_t(x0) * H;  // the zero columns before the box
  for (int x = x0; x <= x1; ++x) {
    if (previous && y0 > 0) {  // zero rows above the box end a run of ones
      rle.counts.push_back(static_cast<uint32_t>(run));
      run = 0;
      previous = 0;
    }
    run += y0;
    for (int y = y0; y <= y1; ++y) {
      const uint8_t v = m.data[size_t(y) * W + x] ? 1 : 0;
      if (v != previous) {
        rle.counts.push_back(static_cast<uint32_t>(run));
        run = 0;
        previous = v;
      }
      ++run;
    }
    if (y1 < H - 1) {  // zero rows below the box
      if (previous) {
        rle.counts.push_back(static_cast<uint32_t>(run));
        run = 0;
        previous = 0;
      }
      run += H - 1 - y1;
    }
  }
  if (previous && x1 < W - 1) {
    rle.counts.push_back(static_cast<uint32_t>(run));
    run = 0;
    previous = 0;
  }
  run += uint64_t(W - 1 - x1) * H;  // the zero columns after it
  rle.counts.push_back(static_cast<uint32_t>(run));
  return rle;
}

// rows >= 0: only the first rows rows are read (the rest zero).
ImageGray8 ReadMask(const fs::path& path, int width, int height, PngScratch* png, int rows = -1) {
  ImageGray8 m = rows >= 0 ? ReadPngGray8Top(path, rows, png) : ReadPngGray8(path, png);
  if (m.width != width || m.height != height)
    throw BadInput(path.string(), "",
                   "a " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                       " mask for a " + std::to_string(width) + "x" + std::to_string(height) +
                       " image");
  return m;
}

}  // namespace

ImageOut AnnotateImage(const BopScene& scene, int im_id, const BopImage& im,
                       const SceneFrames& frames, const std::map<int, ModelData>& models,
                       bool coco_from_masks, PngScratch* png) {
  ImageOut out;
  const Rigid w2c = frames.w2c.at(im_id);
  out.camera.camera.K = im.K;
  out.camera.camera.R_w2c = w2c.R;
  out.camera.camera.t_w2c = w2c.t;
  out.camera.depth_scale = im.depth_scale;
  out.gts = im.gts;
  const std::vector<int>& inst = frames.inst.at(im_id);
  Camera in_camera;  // the camera frame as world: poses are m2c
  in_camera.K = im.K;
  for (size_t g = 0; g < im.gts.size(); ++g) {
    const ModelData& m = models.at(im.gts[g].obj_id);
    GtInfo info;
    ImageGray8 visib, amodal;
    const bool have_visib = !im.masks_visib[g].empty(), have_mask = !im.masks[g].empty();
    if (have_visib && !scene.gt_info)
      visib = ReadMask(scene.dir / im.masks_visib[g], im.width, im.height, png);
    if (scene.gt_info) {
      info = scene.gt_info->at(im_id)[g];
      // For the COCO region: the rows down to bbox_visib's last.
      const Box& bv = info.bbox_visib;
      if (have_visib && coco_from_masks && bv != kNoBox && info.px_count_visib > 0)
        visib =
            ReadMask(scene.dir / im.masks_visib[g], im.width, im.height, png, bv[1] + bv[3] + 1);
      // The amodal mask only where the silhouette leaves the image (its
      // in-image box is then not bbox_obj clipped, in general).
      const Box& o = info.bbox_obj;
      const bool inside = o != kNoBox && o[0] >= 0 && o[1] >= 0 && o[0] + o[2] < im.width &&
                          o[1] + o[3] < im.height;
      if (have_mask && !inside && o != kNoBox)
        amodal = ReadMask(scene.dir / im.masks[g], im.width, im.height, png);
    } else {
      if (have_mask) amodal = ReadMask(scene.dir / im.masks[g], im.width, im.height, png);
      const std::string need = (scene.dir / kSceneGtInfoName).string();
      if (!have_visib || !have_mask)
        throw BadInput(need, std::to_string(im_id) + "[" + std::to_string(g) + "]",
                       "missing: without scene_gt_info.json the visibility is computed from "
                       "mask/ and mask_visib/, and " +
                           std::string(!have_mask ? "mask/" : "mask_visib/") + Pad6(im_id) + "_" +
                           Pad6(static_cast<int64_t>(g)) + ".png is missing too");
      info.bbox_obj = MaskBox(amodal, &info.px_count_all);
      info.bbox_visib = MaskBox(visib, &info.px_count_visib);
      info.px_count_valid = info.px_count_all;
      info.visib_fract =
          info.px_count_all > 0 ? double(info.px_count_visib) / info.px_count_all : 0.0;
    }
    out.infos.push_back(info);
    out.ellipses.push_back(MakeGtEllipse(
        inst[g], info.visib_fract,
        ProjectEllipsoid(Transformed(m.mvee, GtPoseRigid(im.gts[g])), in_camera), info.bbox_visib));
    if (info.px_count_visib == 0 || info.bbox_visib == kNoBox) continue;
    // COCO, as generate writes it: boxes of whole pixels.
    CocoAnnotation a;
    a.category_id = im.gts[g].obj_id;
    const Box& b = info.bbox_visib;
    if (!visib.data.empty()) {
      a.segmentation = EncodeRleInBox(visib, b);
      // A mask with pixels outside bbox_visib (a dataset whose files
      // disagree): the whole mask.
      if (RleArea(a.segmentation) != info.px_count_visib) {
        visib = ReadMask(scene.dir / im.masks_visib[g], im.width, im.height, png);
        a.segmentation = EncodeRle(visib.data.data(), im.height, im.width);
      }
    } else {  // no mask_visib/: the visible box as the region
      std::vector<uint8_t> rect(size_t(im.width) * im.height, 0);
      for (int y = std::max(b[1], 0); y <= std::min(b[1] + b[3], im.height - 1); ++y)
        for (int x = std::max(b[0], 0); x <= std::min(b[0] + b[2], im.width - 1); ++x)
          rect[size_t(y) * im.width + x] = 1;
      a.segmentation = EncodeRle(rect.data(), im.height, im.width);
    }
    a.bbox = {b[0], b[1], b[2] + 1, b[3] + 1};
    // The amodal box of the in-image silhouette.
    Box obj = kNoBox;
    if (!amodal.data.empty()) {
      int64_t n = 0;
      obj = MaskBox(amodal, &n);
    } else if (info.bbox_obj != kNoBox) {
      const Box& o = info.bbox_obj;
      const int x0 = std::max(o[0], 0), y0 = std::max(o[1], 0);
      const int x1 = std::min(o[0] + o[2], im.width - 1), y1 = std::min(o[1] + o[3], im.height - 1);
      if (x1 >= x0 && y1 >= y0) obj = {x0, y0, x1 - x0, y1 - y0};
    }
    a.bbox_obj = obj == kNoBox ? Box{0, 0, 0, 0} : Box{obj[0], obj[1], obj[2] + 1, obj[3] + 1};
    a.ignore = info.visib_fract < kBop19VisibGtMin;
    a.ellipse = out.ellipses.back().ellipse;
    a.visib_fract = info.visib_fract;
    a.inst_id = inst[g];
    out.coco.push_back(std::move(a));
  }
  return out;
}

// Only the GTs (and models) of the given obj_ids; each kept GT remembers

}  // namespace occ::bop_annotate
