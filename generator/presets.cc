#include "generator/presets.h"

namespace occ {

const std::vector<PresetText>& Presets() {
  static const std::vector<PresetText> kPresets = {
      {"tiny", "tests: one scene, 4 objects, 8 views, 160x120", R"({
  "name": "tiny", "split": "test", "seed": 1, "scenes": 1,
  "image": {"width": 160, "height": 120, "hfov_deg": 60, "rgb_samples": 1},
  "objects": [
    {"model": "duck", "size_mm": 110, "count": 1, "role": "target"},
    {"model": ["cup", "fruit", "teapot"], "size_mm": 100, "count": 3, "role": "distractor"}
  ],
  "layout": {"kind": "table", "radius_mm": 160, "compact": true, "targets_first": true},
  "camera": {"trajectory": "orbit", "views": 8, "radius_mm": 420, "elevation_deg": 30},
  "visibility": {"mode": "none"},
  "background": {"kind": "pattern"}
})"},
      {"duck",
       "the paper's Duck set: the duck among 5 or 6 distractors, one sequence "
       "of 100 views at 640x480, duck visibility in [0.3, 0.6] in every view",
       R"({
  "name": "duck", "split": "test", "seed": 1, "scenes": 1,
  "image": {"width": 640, "height": 480, "hfov_deg": 55, "rgb_samples": 2},
  "objects": [
    {"model": "duck", "size_mm": 110, "count": 1, "role": "target"},
    {"model": ["cup", "teapot", "wuson", "fruit"], "size_mm": 130, "count": [5, 6], "role": "distractor"}
  ],
  "layout": {"kind": "table", "radius_mm": 200, "gap_mm": 4, "compact": true,
             "targets_first": true},
  "camera": {"trajectory": "hemisphere", "views": 100, "radius_mm": [520, 640],
             "elevation_range_deg": [5, 25],
             "jitter": {"position_mm": 8, "look_at_mm": 10, "roll_deg": 2}},
  "visibility": {"mode": "sequence", "range": [0.3, 0.6], "candidates_factor": 5, "max_layouts": 30},
  "background": {"kind": "pattern"}
})"},
      {"cups",
       "the paper's Cup set: two scenes of 16 to 19 cups on a table, about 60 "
       "views each",
       R"({
  "name": "cups", "split": "test", "seed": 1, "scenes": 2,
  "image": {"width": 640, "height": 480, "hfov_deg": 55, "rgb_samples": 2},
  "objects": [
    {"model": "cup", "size_mm": 95, "count": [16, 19], "role": "target"}
  ],
  "layout": {"kind": "table", "radius_mm": 260, "gap_mm": 3, "compact": true},
  "camera": {"trajectory": "orbit", "views": 60, "radius_mm": [650, 750],
             "elevation_deg": [28, 40],
             "jitter": {"position_mm": 10, "elevation_deg": 2, "look_at_mm": 10, "roll_deg": 1.5}},
  "visibility": {"mode": "none"},
  "background": {"kind": "pattern"}
})"},
      {"fruit",
       "the SOF set: fruit clusters in a canopy with leaf occluders, 128x128 "
       "crops around the clusters",
       R"({
  "name": "fruit", "split": "test", "seed": 1, "scenes": 8,
  "image": {"width": 128, "height": 128, "hfov_deg": 40, "rgb_samples": 2},
  "objects": [
    {"model": "fruit", "size_mm": 75, "count": [4, 8], "role": "target"}
  ],
  "layout": {"kind": "canopy", "half_extent_mm": [90, 90, 90], "max_tilt_deg": 35,
             "leaves": 30, "leaf_size_mm": 70},
  "camera": {"trajectory": "hemisphere", "views": 24, "radius_mm": [480, 560],
             "elevation_range_deg": [-30, 50],
             "jitter": {"position_mm": 5, "look_at_mm": 8, "roll_deg": 5}},
  "visibility": {"mode": "none"},
  "light": {"elevation_deg": [40, 85], "intensity": [0.8, 1.0], "ambient": 0.35},
  "background": {"kind": "pattern", "color": [0.35, 0.5, 0.3]}
})"},
      {"duck-train",
       "training data for detectors: the duck with occluders redrawn for each "
       "image until its visibility falls in [0.1, 1.0]",
       R"({
  "name": "duck-train", "split": "train", "seed": 1001, "scenes": 4,
  "image": {"width": 640, "height": 480, "hfov_deg": 55, "rgb_samples": 1},
  "objects": [
    {"model": "duck", "size_mm": 110, "count": 1, "role": "target"},
    {"model": ["cup", "teapot", "wuson", "fruit"], "size_mm": 120, "count": [2, 4], "role": "distractor"}
  ],
  "layout": {"kind": "table", "radius_mm": 220, "gap_mm": 4, "compact": true},
  "camera": {"trajectory": "hemisphere", "views": 50, "radius_mm": [480, 700],
             "elevation_range_deg": [5, 60],
             "jitter": {"position_mm": 10, "look_at_mm": 15, "roll_deg": 5}},
  "visibility": {"mode": "per-view", "range": [0.1, 1.0], "max_tries": 60},
  "background": {"kind": "pattern"}
})"},
      {"cups-train",
       "training data for detectors: cups among cups on a table seen as the "
       "cups preset sees them, occluders redrawn for each image until every "
       "cup's visibility falls in [0.1, 1.0]; colours, textures, table, "
       "background and light randomised",
       R"({
  "name": "cups-train", "split": "train", "seed": 2001, "scenes": 16,
  "image": {"width": 640, "height": 480, "hfov_deg": 55, "rgb_samples": 1},
  "objects": [
    {"model": "cup", "size_mm": 95, "count": [10, 16], "role": "target",
     "appearance": {"color_mix": [0, 0.35], "texture": [0, 0.3]}},
    {"model": ["teapot", "wuson", "spider"], "size_mm": 120, "count": [1, 3], "role": "distractor",
     "appearance": {"color_mix": [0.3, 1], "texture": [0, 0.7]}}
  ],
  "layout": {"kind": "table", "radius_mm": 260, "gap_mm": 3, "compact": true,
             "plane_appearance": {"color_mix": [0, 0.8], "texture": [0, 0.5]}},
  "camera": {"trajectory": "orbit", "views": 24, "radius_mm": [600, 780],
             "elevation_deg": [18, 45],
             "jitter": {"position_mm": 10, "elevation_deg": 3, "look_at_mm": 15, "roll_deg": 2.5}},
  "visibility": {"mode": "per-view", "range": [0.1, 1.0], "max_tries": 30, "camera_redraws": 40},
  "light": {"elevation_deg": [20, 88], "intensity": [0.55, 1.25], "ambient": [0.15, 0.5],
            "color_jitter": 0.15},
  "background": {"kind": "pattern", "random_color": true}
})"},
      {"fruit-train",
       "training data for detectors: fruit clusters in a leafy canopy as the "
       "fruit preset, 128x128, each image's camera redrawn until every "
       "fruit's visibility falls in [0.1, 1.0]; colours, textures, leaves, "
       "background and light randomised",
       R"({
  "name": "fruit-train", "split": "train", "seed": 3001, "scenes": 80,
  "image": {"width": 128, "height": 128, "hfov_deg": 40, "rgb_samples": 2},
  "objects": [
    {"model": "fruit", "size_mm": 75, "count": [3, 7], "role": "target",
     "appearance": {"color_mix": [0, 0.3], "texture": [0, 0.25]}}
  ],
  "layout": {"kind": "canopy", "half_extent_mm": [90, 90, 90], "max_tilt_deg": 35,
             "leaves": 30, "leaf_size_mm": 70,
             "leaf_appearance": {"color_mix": [0, 0.5], "texture": [0, 0.5]}},
  "camera": {"trajectory": "hemisphere", "views": 24, "radius_mm": [460, 580],
             "elevation_range_deg": [-30, 50],
             "jitter": {"position_mm": 5, "look_at_mm": 10, "roll_deg": 8}},
  "visibility": {"mode": "per-view", "range": [0.1, 1.0], "camera_redraws": 80},
  "light": {"elevation_deg": [25, 88], "intensity": [0.6, 1.2], "ambient": [0.2, 0.5],
            "color_jitter": 0.15},
  "background": {"kind": "pattern", "random_color": true}
})"},
  };
  return kPresets;
}

}  // namespace occ
