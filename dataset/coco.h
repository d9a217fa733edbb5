// COCO export: run-length encoded masks exactly as pycocotools' maskApi.c,
// and the coco/instances_SPLIT.json structure.
//
// RLE: the mask is read in column-major (Fortran) order; counts alternate
// runs of 0 and 1 starting with 0 (so counts[0] is 0 when the first pixel is
// set). The compressed string (rleToString) stores counts[i] - counts[i-2]
// for i > 2, else counts[i], as 5-bit groups, least significant first, each
// char 48 + group, 0x20 marking "more groups follow", sign taken from bit
// 0x10 of the last group.
//
// instances_SPLIT.json: images {id, file_name (relative to the dataset
// root), width, height, scene_id, im_id}; annotations {id, image_id,
// category_id (= obj_id), segmentation {size: [h, w], counts: string} of
// mask_visib, area (visible pixels), bbox, bbox_obj, iscrowd, ignore, plus
// occbench's ellipse (or null), visib_fract, inst_id}; categories {id, name,
// supercategory}. One annotation per GT with a visible pixel.
//
// Boxes are COCO's: [x, y, w, h] counting whole pixels, w = x_max - x_min + 1
// (pycocotools' toBbox of an RLE, bop_toolkit's bbox_from_binary_mask),
// where BOP's scene_gt_info.json spans pixel centres, w = x_max - x_min. So
//  - bbox is the box of the visible mask (the segmentation), i.e.
//    bbox_visib + [0, 0, 1, 1];
//  - bbox_obj (amodal) is the box of the in-image part of the amodal mask
//    (mask/), as bop_toolkit's calc_gt_coco.py computes its amodal COCO box:
//    inside the image, where scene_gt_info.json's bbox_obj is the whole
//    silhouette's and may leave it. (bop_toolkit writes the amodal box as
//    "bbox" by default and the visible one as "bbox" with --bbox_type modal;
//    occbench's bbox stays the visible one, the box of the segmentation.)
// ignore is 1 for a GT with visib_fract < 0.1 (kBop19VisibGtMin), else 0,
// and iscrowd always 0, as bop_toolkit's calc_gt_coco.py sets them.
// pycocotools' COCOeval overwrites ignore with iscrowd (so it counts those
// GTs); the cocoapi fork that bop_toolkit's eval_bop22_coco.py installs
// keeps ignore apart from iscrowd: a detection matched to an ignored GT is
// then neither a true nor a false positive, and an ignored GT is no miss.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dataset/json_util.h"
#include "geometry/ellipse.h"

namespace occ {

struct Rle {
  int height = 0, width = 0;
  std::vector<uint32_t> counts;
};

// mask: row-major height x width, nonzero = set.
Rle EncodeRle(const uint8_t* mask, int height, int width);
// Row-major 0/1 mask; kFailure when the counts do not sum to h * w.
std::vector<uint8_t> DecodeRle(const Rle& rle);

std::string RleCountsToString(const std::vector<uint32_t>& counts);
// BadInput naming file and field for a malformed string.
std::vector<uint32_t> RleCountsFromString(const std::string& s, const std::string& file = "",
                                          const std::string& field = "");

// The COCO box of a row-major height x width mask's set pixels (nonzero):
// [x, y, w, h], w = x_max - x_min + 1; {0, 0, 0, 0} for an empty mask, as
// pycocotools' toBbox gives.
std::array<int, 4> CocoMaskBox(const uint8_t* mask, int height, int width);

// Number of set pixels (sum of the odd-indexed counts).
int64_t RleArea(const Rle& rle);

// scene_id * 10^6 + im_id: unique over a split.
int64_t CocoImageId(int scene_id, int im_id);

struct CocoImage {
  int64_t id = 0;
  std::string file_name;  // e.g. "train/000000/rgb/000000.png"
  int width = 0, height = 0;
  int scene_id = 0, im_id = 0;
};

struct CocoAnnotation {
  int64_t id = 0;
  int64_t image_id = 0;
  int category_id = 1;                         // obj_id
  Rle segmentation;                            // visible mask
  std::array<int, 4> bbox = {0, 0, 0, 0};      // the visible mask's, COCO's
  std::array<int, 4> bbox_obj = {0, 0, 0, 0};  // the in-image amodal mask's
  bool ignore = false;                         // visib_fract < 0.1
  std::optional<Ellipse> ellipse;
  double visib_fract = 0;
  int inst_id = 0;
};

struct CocoCategory {
  int id = 1;  // obj_id
  std::string name;
  std::string supercategory = "object";
};

// The whole file's object; area is computed from the segmentation. `info`
// is written as given (description, occbench version, dataset hash, ...).
Json BuildCocoInstances(const std::vector<CocoImage>& images,
                        const std::vector<CocoAnnotation>& annotations,
                        const std::vector<CocoCategory>& categories,
                        const Json& info = Json::object());

}  // namespace occ
