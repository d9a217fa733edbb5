// ellipse-cnn's training data: a dataset's images at the network's base
// scale with, per GT, its category, its GT ellipse and its visible pixels
// (as row runs, at the dataset's resolution), and the augmentation of paper
// Sec. V (flip, scale, shift, rotation) with the labels transformed exactly:
// the ellipse through the affine map (an ellipse stays an ellipse), the
// visible box as the box of the transformed visible pixel centres that fall
// inside the crop.
//
// Training reads masks and GT; inference (cnn_detect.h) reads rgb/ only.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "geometry/ellipse.h"
#include "geometry/offsets.h"

namespace occ::cnn {

struct PixelRun {
  int y = 0, x0 = 0, x1 = 0;  // pixel centres (x0..x1, y), inclusive
};

struct TrainObject {
  int category = 0;               // index into the model's categories
  Ellipse ellipse;                // dataset pixels
  std::vector<PixelRun> visible;  // mask_visib, dataset pixels
};

struct TrainImage {
  int scene_id = 0, im_id = 0;
  int width = 0, height = 0;  // dataset pixels
  double f = 1;               // base scale: canvas x = f x + (f - 1) / 2
  int canvas_w = 0, canvas_h = 0;
  std::vector<uint8_t> rgb;  // base canvas, 3 * canvas_w * canvas_h
  std::vector<TrainObject> objects;
};

struct TrainSet {
  std::filesystem::path dir;
  std::string hash;  // the dataset's MANIFEST hash
  std::vector<TrainImage> images;
  int objects = 0;
  // The categories (indices) with at least one GT in the set: training
  // takes no negatives of the others from its images (an unannotated
  // occluder of a category is not background).
  std::vector<int> annotated;
};

// The base scale for an image of width x height: the longer side becomes
// input_long.
double BaseScale(int width, int height, int input_long);

// Reads every image with its GTs that have an ellipse and visible pixels.
// `categories` maps obj_id to a category index via models_info.json's
// "category"; a category not in the list is BadInput naming models_info.json
// (unless add_missing, which appends it).
TrainSet LoadTrainSet(const std::filesystem::path& dir, int input_long,
                      std::vector<std::string>* categories, bool add_missing, int threads);

// An affine map of canvas pixel centres: p' = L p + t.
struct Affine {
  Eigen::Matrix2d L = Eigen::Matrix2d::Identity();
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  Eigen::Vector2d operator()(const Eigen::Vector2d& p) const { return L * p + t; }
};
Affine Compose(const Affine& second, const Affine& first);

// Augmentation parameters of one sample.
struct Augment {
  bool flip = false;
  double scale = 1, rotation = 0;  // rotation in radians
  Eigen::Vector2d centre{0, 0};    // canvas point that lands mid-crop
};

struct Label {
  int category = 0;
  Eigen::Vector4d box{0, 0, 0, 0};  // visible box [x, y, w, h], crop px
  Ellipse ellipse;                  // crop px, canonical
  int pixels = 0;                   // visible pixel centres in the crop
};

// The map from dataset pixels to crop pixels for augmentation a.
Affine CropMap(const TrainImage& im, const Augment& a, int crop_w, int crop_h);

// Labels of an image under a dataset-to-crop map: objects with no visible
// pixel centre inside the crop are dropped.
std::vector<Label> TransformLabels(const TrainImage& im, const Affine& m, int crop_w, int crop_h);

// The exact image of an ellipse under an affine map (canonical).
Ellipse TransformEllipse(const Ellipse& e, const Affine& m);

// The crop's pixels (RGB, 3 * crop_w * crop_h) through the base-canvas part
// of the map (bilinear; outside the image: mid grey).
std::vector<uint8_t> WarpCrop(const TrainImage& im, const Affine& m, int crop_w, int crop_h);

}  // namespace occ::cnn
