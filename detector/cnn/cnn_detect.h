// ellipse-cnn inference: the RGB image alone (rgb/ and the image list of
// scene_camera.json; no mask, depth or GT file is opened) through the
// network (by default twice, the image and its mirror image averaged cell
// by cell: CenterNet's flip test), then CenterNet's decoding: heatmap peaks
// (3x3 maxima) of score at least min_score, at most max_dets per image, each
// with its category, its visible box (hence Q), the ellipse of its offsets
// on Q (eq. 1 inverted), sigma = exp(alpha / 2) for each offset (times the
// model's recalibration factor of the category, when it has one:
// calibrate-detector) and
// sigma_obs = exp(alpha_d / 2);
// then, per category, duplicates suppressed by ellipse IoU (a detection
// whose ellipse overlaps a higher-scored one's by more than nms_iou goes).
// nms_iou is high (0.7) because the whole-object ellipses of an occluder and
// the object it hides genuinely overlap.
#pragma once

#include <filesystem>
#include <vector>

#include "dataset/detections_file.h"

namespace occ::cnn {

struct CnnDetectOptions {
  std::filesystem::path model;  // empty: the bundled default
  int threads = 0;              // 0: all cores
  double min_score = 0.02;
  int max_dets = 100;
  double nms_iou = 0.7;
  // The network's own sigmas, without the model's recalibration factors
  // (cnn_net.h, CnnConfig::sigma_scale): what calibrate-detector fits on.
  bool uncalibrated = false;
  // CenterNet's flip test: the network also sees the mirrored image, and
  // the two passes' heatmaps and regressions are averaged cell by cell
  // (the default; detect --no-flip-test turns it off).
  bool flip_test = true;
};

struct CnnDetectSummary {
  int images = 0, detections = 0;
  double seconds = 0;  // network and decoding, after the image list is read
};

// Whether this build carries a bundled model (detector/models/
// ellipse_cnn_default.pt at configure time).
bool HasDefaultCnnModel();

// Every image of a dataset, in (scene, image) order. BadInput for a dataset
// without rgb/ images, an unreadable model or bad options.
DetectionsFile RunCnnDetector(const std::filesystem::path& dir, const CnnDetectOptions& options,
                              CnnDetectSummary* summary = nullptr);

}  // namespace occ::cnn
