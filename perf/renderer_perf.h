// The renderer's perf cases: a duck scene as the duck preset makes them
// (640 x 480, 55 degrees of horizontal field of view, rgb_samples 2, a
// pattern background; the duck, 110 mm, among four 120 mm distractors, cup,
// teapot, Wuson and fruit, on a table plane, seen from 580 mm), timed side
// by side in one run:
//  (a) a bare Embree primary-ray loop written here (its own device, one BVH
//      per model instanced into a top-level scene, as the renderer does; TBB
//      tiles; rtcIntersect16 packets and, separately, rtcIntersect1), writing
//      visible ids and depth;
//  (b) Renderer::Render with want_rgb = false, want_amodal = false;
//  (c) a whole annotated frame in memory (RGB, depth, ids, every amodal mask),
//      without and with shadow rays.
// Figures (name: value unit), all times the median over options.repeats
// interleaved rounds: render_duck_bare16_ms, render_duck_bare1_ms,
// render_duck_visible_ms, render_duck_frame_ms, render_duck_frame_shadows_ms,
// render_duck_visible_rgb_ms and render_duck_visible_amodal_ms (the parts),
// render_duck_visible_vs_bare and render_duck_frame_vs_bare (ratios to the
// faster bare loop; targets <= 1.3 and <= 3),
// render_duck_frame_shadows_vs_bare, render_duck_layout_us (SetLayout),
// render_duck_build_ms (every AddModel), counts (threads, triangles, amodal
// rays) and render_duck_id_mismatch_px (pixels where (a) and (b) disagree on
// the visible id; boundary rounding).
#pragma once

#include "perf/perf.h"

namespace occ {

// Runs the cases when options.filter is empty or "render_duck" contains it;
// returns the number of cases run (0 or 1). Throws occ::Error when the
// bundled models cannot be read from options.models_dir.
int RendererPerfCases(const PerfOptions& options, const PerfFigure& figure);

}  // namespace occ
