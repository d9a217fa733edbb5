// 2D scoring of detections (SPEC section 6, the paper's Table III metrics).
//
// GTs: every GT entry with an ellipse and a visible pixel. A detection and
// a GT of the same image and obj_id are compared by their ellipses
// (DetectionEllipse: the inscribed ellipse for a box-only detection).
//  - AP (COCO): per image and class the detections in descending score (a
//    stable sort: ties keep file order), at most max_dets; each takes the
//    unmatched GT of highest IoU that passes the criterion (ties to the later
//    GT, as COCO), non-ignored GTs before ignored ones. Per class, all images'
//    detections in descending score (stable; ties in image order); precision
//    made monotone, sampled at the 101 recalls 0, 0.01, ..., 1 (the first point
//    reaching each recall; 0 beyond the last); AP is the mean over the classes
//    with at least one counted GT, in percent.
//  - Criteria: IoU >= t for t in 0.70:0.05:0.90 (AP_star the mean, AP80);
//    for APtheta, IoU >= 0.7 and an axis-angle error (eq. 3, degrees) <= t
//    for t in 45, 35, 25, 15, 5 (APtheta_star the mean).
//  - MR (Dollar et al.): per class, the miss rate 1 - recall against false
//    positives per image (over all images of the set) after each detection
//    in score order, the curve starting at (0, 1); at each of the nine FPPI
//    points 10^-2, 10^-1.75, ..., 10^0 the miss rate of the last operating
//    point at or below it; log-average exp(mean log max(mr, 1e-10)); mean
//    over classes, percent. MR_star the mean over the five IoUs, MR80.
//  - Visibility bins [lo, hi) (the last one closed): a GT outside the bin is
//    ignored, not missed: a detection matched to it counts neither way, and
//    so does an unmatched detection whose highest-IoU GT is ignored (the
//    analogue of COCO ignoring unmatched detections outside an area range).
//    The ignore flag is honoured as such (pycocotools overwrites it with
//    iscrowd; there is no crowd here).
// A metric without any counted GT is NaN (null in result files).
//
// Classes: obj_id, or, for detections that carry a category (SPEC section
// 6), the models' categories: each GT's class is its model's category
// (models_info.json), so every cup variant of the cups preset counts as one
// class "cup" and a detection of category cup may match any of them. The
// category path (ToCategoryClasses) only renumbers the classes; the
// evaluation is the same code, so a dataset whose obj_ids and categories
// coincide one to one scores the same either way.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "dataset/detections_file.h"
#include "dataset/models.h"
#include "dataset/scene_io.h"

namespace occ {

struct GtItem {
  int scene_id = 0, im_id = 0, obj_id = 0, inst_id = 0;
  Ellipse ellipse;
  double visib_fract = 1;
};

struct Score2dOptions {
  std::vector<double> iou_thresholds = {0.70, 0.75, 0.80, 0.85, 0.90};
  std::vector<double> angle_thresholds_deg = {45, 35, 25, 15, 5};
  double angle_iou = 0.7;
  int max_dets = 100;    // per image and class, as COCO
  double bin_width = 0;  // > 0: visibility bins [0, w), [w, 2w), ...
};

// The most visibility bins `score --by visibility` makes (README, Input
// limits): --bin-width at least 0.001.
inline constexpr int kMaxVisibilityBins = 1000;

// The visibility bins of width w (VisibilityBinWidthProblem(w) empty):
// ceil(1 / w), less 1e-9 for w's rounding (0.1 makes 10 bins).
int VisibilityBinCount(double width);

// Why `width` cannot be a visibility bin width (outside (0, 1], or more
// than kMaxVisibilityBins bins), or "" when it can: for `score --bin-width`
// and the sweep's visibility_bin_width.
std::string VisibilityBinWidthProblem(double width);

struct Metrics2d {
  int gts = 0;                           // counted (non-ignored) GTs
  int classes = 0;                       // classes with a counted GT
  std::vector<double> ap, mr, ap_theta;  // per threshold, percent
  double AP_star = 0, AP80 = 0, MR_star = 0, MR80 = 0, APtheta_star = 0;
};

struct VisibilityBin {
  double lo = 0, hi = 1;
  Metrics2d metrics;
};

struct Score2d {
  int images = 0, detections = 0;
  Metrics2d overall;
  std::vector<VisibilityBin> bins;
};

// The counted GTs of the scenes, in (scene, image, GT index) order.
std::vector<GtItem> CollectGt2d(const std::map<int, SceneAnnotations>& scenes);
int CountImages(const std::map<int, SceneAnnotations>& scenes);

// The metrics with GTs outside [vis_lo, vis_hi) ignored (vis_hi >= 1 takes
// visibility 1 in); num_images for FPPI.
Metrics2d Evaluate2d(const std::vector<GtItem>& gts, const std::vector<Detection>& dets,
                     int num_images, double vis_lo, double vis_hi,
                     const Score2dOptions& options = {});

// Scoring by category: every GT's obj_id replaced by its class, the index
// (1, 2, ...) of its model's category among the sorted categories of
// `categories`, and every detection's obj_id by the class of its category.
// kFailure for a GT whose obj_id has no category or a detection without a
// category or with an unknown one (CheckDetectionsMatch refuses those).
void ToCategoryClasses(const ModelCategories& categories, std::vector<GtItem>* gts,
                       std::vector<Detection>* dets);

// Classes by obj_id; when the detections carry categories (the first one
// says, see detections_file.h), by category, and `categories` must be given.
Score2d ScoreDetections(const std::vector<Detection>& dets,
                        const std::map<int, SceneAnnotations>& scenes,
                        const Score2dOptions& options = {},
                        const ModelCategories* categories = nullptr);

// COCO's greedy matching at one IoU threshold with nothing ignored:
// (detection index, GT index) pairs.
std::vector<std::pair<int, int>> MatchDetections(const std::vector<GtItem>& gts,
                                                 const std::vector<Detection>& dets,
                                                 double iou_threshold, int max_dets = 100);

// The log-average miss rate of one miss-rate curve (exposed for tests):
// points (fppi, mr) in detection order, starting implicitly at (0, 1).
double LogAverageMissRate(const std::vector<double>& fppi, const std::vector<double>& mr);

}  // namespace occ
