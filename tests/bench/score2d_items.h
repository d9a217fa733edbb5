// GT items and detections for the 2D scoring tests (score2d_test.cc,
// score2d_category_test.cc), by image, obj_id and ellipse.
#pragma once

#include <string>

#include "bench/score2d.h"

namespace occ::test {

inline GtItem Gt(int im, int obj, Ellipse e, double vis = 1, int scene = 0) {
  GtItem g;
  g.scene_id = scene;
  g.im_id = im;
  g.obj_id = obj;
  g.ellipse = e;
  g.visib_fract = vis;
  return g;
}

inline Detection Det(int im, int obj, Ellipse e, double score, int scene = 0) {
  Detection d;
  d.scene_id = scene;
  d.im_id = im;
  d.obj_id = obj;
  d.score = score;
  d.ellipse = e;
  return d;
}

// A detection carrying a category ("" for none: its obj_id counts).
inline Detection Det(int im, int obj, const std::string& category, Ellipse e, double score) {
  Detection d = Det(im, obj, e, score);
  d.category = category;
  return d;
}

}  // namespace occ::test
