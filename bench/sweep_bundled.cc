// The bundled sweep configs (`occbench sweep --config NAME`); README lists
// them. Each is also a template for users' own configs.
#include "bench/sweep.h"

namespace occ {

const std::vector<BundledSweep>& BundledSweeps() {
  static const std::vector<BundledSweep> sweeps = {
      {"paper",
       "the paper's tables on duck and cups: 2D AP*, AP80, MR*, MR80, APtheta* "
       "per detector, 3D O3D and errors per estimator at view ratios 1, 1/2, 1/4",
       R"({
  "format": "occbench-sweep/1", "name": "paper",
  "datasets": [
    {"name": "duck", "preset": "duck", "seed": 1},
    {"name": "cups", "preset": "cups", "seed": 1}
  ],
  "detectors": ["bbox", "maskfit", "ellipse-unc", "ellipse-cnn"],
  "estimators": ["bbox-plus", "ellipse-plus", "e-var", "evar-kl"],
  "estimate_from": ["ellipse-unc", "ellipse-cnn"],
  "view_ratios": [1, 0.5, 0.25],
  "visibility_bin_width": 0.1
})"},
      {"visibility",
       "metrics against visibility: the duck scene (20 views) with occluders "
       "redrawn per view until the duck's visibility falls in each of four bins",
       R"({
  "format": "occbench-sweep/1", "name": "visibility",
  "datasets": [
    {"name": "duck-vis", "preset": "duck", "seed": 1,
     "override": {"camera": {"views": 20},
                  "visibility": {"mode": "per-view", "max_tries": 400}},
     "visibility_bins": [[0.1, 0.3], [0.3, 0.5], [0.5, 0.7], [0.7, 1.0]]}
  ],
  "detectors": ["bbox", "maskfit", "ellipse-unc", "ellipse-cnn"],
  "estimators": ["bbox-plus", "ellipse-plus", "e-var", "evar-kl"],
  "estimate_from": ["ellipse-unc", "ellipse-cnn"],
  "view_ratios": [1],
  "visibility_bin_width": 0.1
})"},
      {"views",
       "view-count sensitivity: O3D of every estimator against K = 3, 4, 6, 8, "
       "12, 16, 24 and all views, on duck and cups",
       R"({
  "format": "occbench-sweep/1", "name": "views",
  "datasets": [
    {"name": "duck", "preset": "duck", "seed": 1},
    {"name": "cups", "preset": "cups", "seed": 1}
  ],
  "detectors": ["ellipse-unc", "ellipse-cnn"],
  "estimators": ["bbox-plus", "ellipse-plus", "e-var", "evar-kl"],
  "estimate_from": ["ellipse-unc", "ellipse-cnn"],
  "views": [3, 4, 6, 8, 12, 16, 24, "all"]
})"},
      {"demo",
       "a small paper sweep for `occbench demo`: a 30-view duck sequence and one "
       "24-view cup scene, every detector and estimator",
       R"({
  "format": "occbench-sweep/1", "name": "demo",
  "datasets": [
    {"name": "duck", "preset": "duck", "seed": 1,
     "override": {"camera": {"views": 30}, "visibility": {"max_layouts": 12}}},
    {"name": "cups", "preset": "cups", "seed": 1,
     "override": {"scenes": 1, "camera": {"views": 24}}}
  ],
  "detectors": ["bbox", "maskfit", "ellipse-unc", "ellipse-cnn"],
  "estimators": ["bbox-plus", "ellipse-plus", "e-var", "evar-kl"],
  "estimate_from": ["ellipse-unc", "ellipse-cnn"],
  "view_ratios": [1, 0.5, 0.25],
  "views": [6],
  "visibility_bin_width": 0.2
})"},
  };
  return sweeps;
}

}  // namespace occ
