// The static planner (visibility modes none and sequence; generator/scene_plan.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "generator/internal/plan_internal.h"
#include "util/error.h"

namespace occ::planner {
namespace {

// Sequence mode: candidates are first traced at 1/kCoarse resolution and
// checked against the range widened by kCoarseSlack.
constexpr int kCoarse = 3;
constexpr double kCoarseSlack = 0.08;
constexpr double kCoarseMargin = 0.02;

}  // namespace

PlannedScene PlanStatic(const PlanContext& ctx, int scene_id) {
  const GeneratorConfig& c = *ctx.config;
  const VisibilityConfig& vc = c.visibility;
  const bool sequence = vc.mode == VisibilityMode::kSequence;
  std::vector<int> unused;
  const std::vector<LayoutItem> items = DrawItems(ctx, scene_id, true, &unused);
  const int candidates = c.camera.views * (sequence ? vc.candidates_factor : 1);
  const int attempts = sequence ? vc.max_layouts : 1;
  int best_kept = -1;
  double best_lo = 1, best_hi = 0;
  for (int a = 0; a < attempts; ++a) {
    Rng layout_rng = StreamRng(c.seed, scene_id, a, Stream::kLayoutPlacement);
    PlannedScene scene;
    scene.scene_id = scene_id;
    scene.layout = Place(ctx, items, &layout_rng);
    scene.instances = Annotated(scene.layout, *ctx.models);
    const std::vector<Camera> cams =
        DrawCameras(ctx, scene_id, a, candidates, ClusterCentre(scene.layout));
    CheckCameras(ctx, scene_id, cams, AllMvees(scene.layout, {}));
    std::vector<int> kept;
    if (!sequence) {
      for (int v = 0; v < candidates; ++v) kept.push_back(v);
    } else {
      const std::vector<int> targets = TargetPositions(scene.layout);
      double lo = 1, hi = 0;
      // A coarse look at every candidate keeps those near the range ...
      VisibilityConfig loose = vc;
      loose.min = std::max(0.0, vc.min - kCoarseSlack);
      loose.max = std::min(1.0, vc.max + kCoarseSlack);
      loose.min_visible_px = 0;
      VisibilityConfig tight = vc;  // coarse estimate well inside the range
      tight.min = vc.min + kCoarseMargin;
      tight.max = vc.max - kCoarseMargin;
      tight.min_visible_px = 0;
      std::vector<int> near, inside;
      for (int v = 0; v < candidates; ++v) {
        const auto coarse =
            Measure(ctx, scene.layout, {}, scene.instances, targets, cams[v], kCoarse);
        const TargetCheck tl = CheckTargets(loose, targets, coarse);
        lo = std::min(lo, tl.lo);
        hi = std::max(hi, tl.hi);
        if (!tl.ok) continue;
        near.push_back(v);
        if (CheckTargets(tight, targets, coarse).ok) inside.push_back(v);
      }
      // ... then views spread evenly along the sequence are drawn from them
      // (first from those whose coarse estimate lies well inside the range,
      // then from all near it) and checked exactly at full resolution; a
      // view that fails leaves the pool and the spread is drawn again. Only
      // the views kept and the failures pay for a full-resolution check.
      const int N = c.camera.views;
      std::map<int, bool> exact;  // candidate -> passes the exact check
      for (const std::vector<int>* tier : {&inside, &near}) {
        std::vector<int> pool;
        for (int v : *tier)
          if (!exact.count(v) || exact[v]) pool.push_back(v);
        while (kept.empty() && static_cast<int>(pool.size()) >= N) {
          std::vector<int> pick;
          const int K = static_cast<int>(pool.size());
          for (int i = 0; i < N; ++i)
            pick.push_back(
                pool[N == 1 ? 0 : static_cast<int>(std::llround(double(i) * (K - 1) / (N - 1)))]);
          bool all = true;
          for (int v : pick) {
            auto it = exact.find(v);
            if (it == exact.end()) {
              const auto vis = Measure(ctx, scene.layout, {}, scene.instances, targets, cams[v]);
              const TargetCheck tc = CheckTargets(vc, targets, vis);
              lo = std::min(lo, tc.lo);
              hi = std::max(hi, tc.hi);
              it = exact.emplace(v, tc.ok).first;
            }
            all = all && it->second;
          }
          if (all) kept = pick;
          std::vector<int> rest;
          for (int v : pool)
            if (!exact.count(v) || exact[v]) rest.push_back(v);
          pool = rest;
        }
        if (!kept.empty()) break;
      }
      int passing = 0;
      for (int v : near) passing += !exact.count(v) || exact[v];
      if (kept.empty() && passing > best_kept) {
        best_kept = passing;
        best_lo = lo;
        best_hi = hi;
      }
      if (kept.empty()) continue;
    }
    // A static scene keeps one light and background along its sequence.
    Rng light_rng = StreamRng(c.seed, scene_id, 0, Stream::kLight);
    const Light light = DrawLight(c.light, &light_rng);
    Rng bg_rng = StreamRng(c.seed, scene_id, 0, Stream::kBackground);
    const Background bg = DrawBackground(ctx, &bg_rng);
    for (int v : kept) {
      PlannedView view;
      view.camera = cams[v];
      view.light = light;
      view.background = bg;
      view.candidate = v;
      scene.views.push_back(view);
    }
    return scene;
  }
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "scene %d: after %d layouts, at most about %d of %d candidate views had every "
                "target's visibility in %s (%d needed); target visibility reached %.3f to %.3f",
                scene_id, attempts, best_kept, candidates, RangeText(vc).c_str(), c.camera.views,
                best_lo, best_hi);
  throw ctx.Bad("visibility.range", buf);
}

}  // namespace occ::planner
