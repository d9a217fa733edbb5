// The per-view planner (visibility mode per-view; generator/scene_plan.h):
// a static layout of the targets, and for each view occluders drawn afresh
// until every target's visibility lies in the range.
#include <algorithm>
#include <cstdio>

#include "generator/internal/plan_internal.h"
#include "generator/occluders.h"
#include "scenes/collision.h"
#include "util/error.h"

namespace occ::planner {
namespace {

// The aimed fallback (occluders.h AimedGroup): a grid of kGrid shifts
// measured coarsely, then up to kBisect bisections between neighbours on
// opposite sides of the range; up to kAimedTries groups from each of the
// view's camera and kCameraRedraws cameras drawn afresh.
constexpr int kGrid = 13, kBisect = 12, kAimedTries = 3, kCameraRedraws = 24;

// The search for one view of a per-view scene: occluder placements are
// measured from the current camera, and the first whose measurement at full
// resolution puts every target in the range becomes the scene's next view.
// It alone changes the scene while the view is searched: it appends the
// view, and the layout's models that only occluders drawn afresh use.
class ViewSearch {
 public:
  // `distractors`: the scene's occluder models (indices into ctx.models),
  // in the layout's model list from `base` on.
  ViewSearch(const PlanContext& ctx, PlannedScene* scene, const std::vector<int>& targets,
             const std::vector<int>& distractors, int base, int view)
      : ctx_(ctx),
        scene_(scene),
        targets_(targets),
        distractors_(distractors),
        base_(base),
        view_(view),
        models_(&distractors) {}

  // The camera the next placements are seen from.
  void SetCamera(const Camera& camera) { camera_ = camera; }
  const Camera& camera() const { return camera_; }
  // The occluder models the next placements number (PlacedObject::model is
  // a position in this list): the scene's distractors or models drawn
  // afresh (RedrawnOccluderModels).
  void SetModels(const std::vector<int>& models) { models_ = &models; }
  const std::vector<int>& models() const { return *models_; }
  const Layout& layout() const { return scene_->layout; }

  // Measures the targets' visibility with `extra` as the occluders and
  // returns its check in *out (when given). At full resolution (coarse 1),
  // a placement that puts every target in the range becomes the view: true.
  // With coarse > 1 it only measures (Measure's coarse look).
  bool Try(std::vector<PlacedObject> extra, TargetCheck* out, int coarse) {
    const VisibilityConfig& vc = ctx_.config->visibility;
    for (PlacedObject& o : extra) o.model = LayoutModel(o.model);
    const auto vis =
        Measure(ctx_, scene_->layout, extra, scene_->instances, targets_, camera_, coarse);
    TargetCheck tc = CheckTargets(vc, targets_, vis);
    if (coarse > 1) {
      tc.ok = false;
      if (out) *out = tc;
      return false;
    }
    if (out) *out = tc;
    const double gap = std::max({0.0, vc.min - tc.lo, tc.hi - vc.max});
    if (gap < best_gap_) {
      best_gap_ = gap;
      best_lo_ = tc.lo;
      best_hi_ = tc.hi;
    }
    if (!tc.ok) return false;
    const GeneratorConfig& c = *ctx_.config;
    PlannedView view;
    view.camera = camera_;
    view.extra = std::move(extra);
    view.candidate = view_;
    Rng light_rng = StreamRng(c.seed, scene_->scene_id, view_, Stream::kLight);
    view.light = DrawLight(c.light, &light_rng);
    Rng bg_rng = StreamRng(c.seed, scene_->scene_id, view_, Stream::kBackground);
    view.background = DrawBackground(ctx_, &bg_rng);
    scene_->views.push_back(std::move(view));
    return true;
  }

  // The full-resolution measurement closest to the range: its targets'
  // lowest and highest visibility (for the error when none meets it).
  double closest_lo() const { return best_lo_; }
  double closest_hi() const { return best_hi_; }

 private:
  // The layout's model index of occluder `k` of models(): the scene's
  // distractors are there from base_ on; a model that only occluders drawn
  // afresh use is appended once.
  int LayoutModel(int k) {
    if (models_ == &distractors_) return base_ + k;
    const LibraryModel* m = ctx_.models->models[(*models_)[k]].get();
    auto& lm = scene_->layout.models;
    const auto it = std::find(lm.begin() + base_, lm.end(), m);
    const int index = static_cast<int>(it - lm.begin());
    if (it == lm.end()) lm.push_back(m);
    return index;
  }

  const PlanContext& ctx_;
  PlannedScene* scene_;
  const std::vector<int>& targets_;
  const std::vector<int>& distractors_;
  const int base_, view_;
  const std::vector<int>* models_;
  Camera camera_;
  double best_gap_ = 1e9, best_lo_ = 0, best_hi_ = 0;
};

// Slides the group across the target (occluders.h DrawAimedGroup) until the
// search accepts a shift: a grid of shifts measured coarsely (1/4 of the
// resolution), each recorded with the side of the range its visibility fell
// on, then bisection at full resolution between grid neighbours on opposite
// sides.
bool SlideAimedGroup(const PlanContext& ctx, const AimedGroup& g, ViewSearch* search) {
  if (g.members.empty()) return false;
  const VisibilityConfig& vc = ctx.config->visibility;
  auto side_of = [&](const TargetCheck& tc) {
    return tc.lo < vc.min ? -1 : (tc.hi > vc.max ? 1 : 0);
  };
  auto placed = [&](double shift) {
    return PlaceAimedGroup(ctx, search->layout(), search->models(), search->camera(), g, shift);
  };
  const double half = g.half_width + g.unit;
  std::vector<std::pair<double, int>> grid;  // shift, -1 below / +1 above / 0 neither
  for (int i = 0; i < kGrid; ++i) {
    const double shift = -half + 2 * half * i / (kGrid - 1);
    TargetCheck tc;
    search->Try(placed(shift), &tc, 4);
    grid.emplace_back(shift, side_of(tc));
  }
  for (size_t i = 0; i + 1 < grid.size(); ++i) {
    if (grid[i].second * grid[i + 1].second != -1) continue;
    double s0 = grid[i].first, s1 = grid[i + 1].first;  // on grid[i]'s side, on the other
    for (int k = 0; k < kBisect; ++k) {
      const double mid = 0.5 * (s0 + s1);
      TargetCheck tc;
      if (search->Try(placed(mid), &tc, 1)) return true;
      const int side = side_of(tc);
      if (side == 0) break;  // in the range but short of visible pixels, or targets split
      (side == grid[i].second ? s0 : s1) = mid;
    }
  }
  return false;
}

}  // namespace

PlannedScene PlanPerView(const PlanContext& ctx, int scene_id) {
  const GeneratorConfig& c = *ctx.config;
  const VisibilityConfig& vc = c.visibility;
  std::vector<int> distractors;
  std::vector<LayoutItem> items = DrawItems(ctx, scene_id, false, &distractors);
  Rng layout_rng = StreamRng(c.seed, scene_id, 0, Stream::kLayoutPlacement);
  PlannedScene scene;
  scene.scene_id = scene_id;
  scene.layout = Place(ctx, items, &layout_rng);
  // Occluder models join the layout's model list so extras can index it.
  const int base = static_cast<int>(scene.layout.models.size());
  for (int m : distractors) scene.layout.models.push_back(ctx.models->models[m].get());
  scene.instances = Annotated(scene.layout, *ctx.models);
  const std::vector<int> targets = TargetPositions(scene.layout);
  int target_obj = 0;
  for (size_t i = 0; i < scene.layout.objects.size(); ++i)
    if (scene.layout.objects[i].role == Role::kTarget) {
      target_obj = static_cast<int>(i);
      break;
    }
  const Eigen::Vector3d centre = ClusterCentre(scene.layout);
  const std::vector<Camera> cams = DrawCameras(ctx, scene_id, 0, c.camera.views, centre);
  const std::vector<Ellipsoid> solids = AllMvees(scene.layout, {});
  CheckCameras(ctx, scene_id, cams, solids);
  // Without occluders every draw measures the same view: one is enough.
  const int tries = distractors.empty() ? 1 : vc.max_tries;
  const int aimed_tries = std::min(vc.max_tries, kAimedTries);
  for (size_t v = 0; v < cams.size(); ++v) {
    const int view = static_cast<int>(v);
    ViewSearch search(ctx, &scene, targets, distractors, base, view);
    search.SetCamera(cams[v]);
    auto draw = [&](Stream stream, uint64_t index) {
      Rng rng = StreamRng(c.seed, scene_id, view, stream, index);
      return search.Try(
          DrawOccluders(ctx, scene.layout, distractors, search.camera(), target_obj, &rng), nullptr,
          1);
    };
    bool done = false;
    for (int t = 0; t < tries && !done; ++t) done = draw(Stream::kOccluderDraw, t);
    // visibility.camera_redraws: the same draws from cameras drawn afresh.
    for (int r = 1; r <= vc.camera_redraws && !done; ++r) {
      const Camera redrawn =
          RedrawnCamera(ctx, scene_id, view, Stream::kRedrawnCamera, r - 1, centre);
      if (CameraInsideEllipsoid(redrawn, solids)) continue;
      search.SetCamera(redrawn);
      for (int t = 0; t < tries && !done; ++t)
        done = draw(Stream::kRedrawnOccluderDraw, static_cast<uint64_t>(r) * vc.max_tries + t);
    }
    if (!done) search.SetCamera(cams[v]);
    // Independent draws missed the range: aim the whole group of occluders
    // and slide it (DrawAimedGroup), from the view's camera and then from
    // redrawn ones. Views the draws above met keep their bytes; an aimed
    // group costs up to kGrid + kBisect measurements.
    std::vector<int> redrawn_models;
    for (int a = 0; a <= kCameraRedraws && !done && !distractors.empty(); ++a) {
      if (a > 0) {
        // From high up a low occluder hides little of the target, and the
        // scene's distractors may all be too low or too small for the
        // range: the view's camera is drawn again, anywhere on the
        // trajectory's cap, and its occluders from the distractor groups.
        const Camera redrawn =
            RedrawnCamera(ctx, scene_id, view, Stream::kAimedCamera, a - 1, centre);
        if (CameraInsideEllipsoid(redrawn, solids)) continue;
        search.SetCamera(redrawn);
        redrawn_models = RedrawnOccluderModels(ctx, scene_id, view, a - 1);
        if (redrawn_models.empty()) continue;
        search.SetModels(redrawn_models);
      }
      for (int t = 0; t < aimed_tries && !done; ++t) {
        Rng rng = StreamRng(c.seed, scene_id, view, Stream::kAimedGroup,
                            static_cast<uint64_t>(a) * aimed_tries + t);
        const AimedGroup g =
            DrawAimedGroup(ctx, scene.layout, search.models(), search.camera(), target_obj, &rng);
        done = SlideAimedGroup(ctx, g, &search);
      }
    }
    if (!done) {
      char buf[240];
      std::snprintf(buf, sizeof buf,
                    "scene %d, view %zu: no occluder draw in %d tries, nor %d aimed groups from "
                    "each of %d cameras, put every target's visibility in %s (closest: %.3f to "
                    "%.3f)",
                    scene_id, v, vc.max_tries, aimed_tries, kCameraRedraws + 1,
                    RangeText(vc).c_str(), search.closest_lo(), search.closest_hi());
      std::string message = buf;
      if (vc.camera_redraws > 0)
        message += "; also tried from " + std::to_string(vc.camera_redraws) +
                   " redrawn cameras (visibility.camera_redraws)";
      throw ctx.Bad("visibility.range", message);
    }
  }
  return scene;
}

}  // namespace occ::planner
