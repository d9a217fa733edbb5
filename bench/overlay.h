// `occbench show`: overlay pictures of a dataset's views, read from disk as
// an outside method would (dataset/ readers only).
//
// On the RGB view:
//  - GT ellipses (scene_gt_ellipse.json) in green, each labelled with its
//    inst_id and visib_fract ("#2 v0.41") above it; a GT with no ellipse
//    (ellipsoid not wholly in front of the camera) is labelled at its
//    visible box;
//  - detections of the image (detections_file.h) in red: DetectionEllipse
//    (the ellipse, else offsets on Q, else the box's inscribed ellipse),
//    with the score and sigma_obs beside it ("0.93 so1.2") and the six
//    offset sigmas below that ("sd .12 .10 .08 .07 .05 .03"), where given;
//  - estimated ellipsoids of the scene (estimates_file.h) projected into
//    the view (geometry/projection.h) in cyan; those not wholly in front of
//    the camera are skipped.
// Views under 320 px wide (and contact sheet tiles) get the GT labels and
// the detections' scores and sigma_obs only: no legend, no six sigmas, no
// estimate labels. Drawn with OpenCV (anti-aliased lines, Hershey text with a
// dark outline) at the view's resolution times `scale` (pixel centres map as u'
// = (u + 0.5) scale - 0.5).
//
// A contact sheet (--grid) tiles many views of the scene, each scaled to
// tile_width pixels wide, in rows of `columns`, with the image id in a
// corner.
//
// Bad input (BadInput naming the file and field): no such scene or image,
// a detections or estimates file for another dataset (its "dataset" hash)
// or naming scenes, images or instances the dataset lacks, unreadable files.
// Everything is read and checked before anything is written; the PNG is
// written atomically.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dataset/detections_file.h"
#include "dataset/estimates_file.h"
#include "dataset/png_io.h"
#include "dataset/scene_io.h"

namespace occ {

struct OverlayInputs {
  std::filesystem::path data;
  int scene_id = 0;
  std::filesystem::path scene_dir;
  SceneAnnotations scene;
  std::optional<DetectionsFile> detections;  // checked against the dataset
  std::optional<EstimatesFile> estimates;
};

// Reads the scene and the optional method files (empty path: none) and
// checks them against the dataset.
OverlayInputs LoadOverlayInputs(const std::filesystem::path& data, int scene_id,
                                const std::filesystem::path& detections = {},
                                const std::filesystem::path& estimates = {});

// BadInput (scene_camera.json, field `option`) unless the scene has im_id.
void CheckImageId(const OverlayInputs& in, int im_id, const std::string& option = "--image");

// The view im_id with its overlays, scale > 0 times its size; with_labels
// false: shapes only.
ImageRgb8 DrawOverlay(const OverlayInputs& in, int im_id, double scale = 1,
                      bool with_labels = true);

struct GridOptions {
  int tile_width = 320;  // px; the height keeps the view's aspect ratio
  int columns = 0;       // 0: ceil(sqrt(number of views))
  bool labels = true;    // false: shapes only, no image ids
};

// Tiles of DrawOverlay, in the order given; gaps of 2 px, dark background.
ImageRgb8 DrawContactSheet(const OverlayInputs& in, const std::vector<int>& im_ids,
                           const GridOptions& options = {});

// Image ids for a sheet: `list` ("0,4,8" or "0-7,12"; empty: all), then
// every k-th of those (k >= 1). BadInput naming `option` for a malformed
// list or an id the scene lacks.
std::vector<int> SelectImages(const OverlayInputs& in, const std::string& list, int every);

// Encodes (zlib 9, adaptive filters: pictures for documents) and writes
// atomically.
void WriteOverlayPng(const std::filesystem::path& path, const ImageRgb8& image);

}  // namespace occ
