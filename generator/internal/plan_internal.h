// Inside the scene planner (generator/scene_plan.h): the draws and
// measurements that the static (sequence) planner, plan_static.cc, and the
// per-view planner, plan_per_view.cc, share. Not for use outside
// generator/scene_plan*.cc and plan_*.cc.
#pragma once

#include <string>
#include <vector>

#include "generator/scene_plan.h"
#include "generator/streams.h"

namespace occ::planner {

constexpr double kDeg = 3.14159265358979323846 / 180;

// Errors from scenes/ name a field but no file: they are about the config,
// and are thrown again naming its origin (fields prefixed with `prefix`).
[[noreturn]] void Rethrow(const PlanContext& ctx, const Error& e, const std::string& prefix);

// The config's layout of `items` (scenes/layout.h MakeLayout).
Layout Place(const PlanContext& ctx, const std::vector<LayoutItem>& items, Rng* rng);

// The scene's objects (Stream::kSceneObjects): per group a count from its
// range and per instance a model of its pool, grouped into layout items in
// first-drawn order. Without distractors_as_items, the distractors' models
// go to *distractor_models instead (per-view scenes' occluders).
std::vector<LayoutItem> DrawItems(const PlanContext& ctx, int scene_id, bool distractors_as_items,
                                  std::vector<int>* distractor_models);

Light DrawLight(const LightConfig& lc, Rng* rng);
// `ctx` names the config in errors (an image folder without images).
Background DrawBackground(const PlanContext& ctx, Rng* rng);

// The trajectory's `count` cameras around `target` (Stream::kTrajectory of
// view `attempt`).
std::vector<Camera> DrawCameras(const PlanContext& ctx, int scene_id, int attempt, int count,
                                const Eigen::Vector3d& target);

// A camera drawn afresh for view `view` of a per-view scene (`stream`
// kAimedCamera or kRedrawnCamera, draw `index`): anywhere on the
// trajectory's cap (for an orbit, the band of its elevation range) at a
// radius of its range, aimed and jittered as the trajectory's own views.
Camera RedrawnCamera(const PlanContext& ctx, int scene_id, int view, Stream stream, uint64_t index,
                     const Eigen::Vector3d& target);

// Bad input (camera.radius_mm) when a camera lies inside an object's MVEE.
void CheckCameras(const PlanContext& ctx, int scene_id, const std::vector<Camera>& cams,
                  const std::vector<Ellipsoid>& solids);

std::vector<Ellipsoid> AllMvees(const Layout& layout, const std::vector<PlacedObject>& extra);
// The annotated objects of a layout, in inst_id order, with their obj_ids.
std::vector<AnnotatedInstance> Annotated(const Layout& layout, const ModelSet& models);
// The inst_ids of the targets.
std::vector<int> TargetPositions(const Layout& layout);

// Visibility summary of the targets in one view: min and max over targets,
// and whether every target qualifies.
struct TargetCheck {
  bool ok = true;
  double lo = 1, hi = 0;
};

TargetCheck CheckTargets(const VisibilityConfig& vc, const std::vector<int>& targets,
                         const std::vector<InstanceVisibility>& vis);

// "[min, max]" of the range, for messages.
std::string RangeText(const VisibilityConfig& vc);

// Visibility of the targets (inst_ids `targets`) in one view; the other
// instances still occlude but are traced as unlabelled geometry (no amodal
// pass), and their entries say nothing. With coarse = k > 1 the view is
// traced at 1/k of the resolution (the same field of view), for a cheap
// first look at many candidate views.
std::vector<InstanceVisibility> Measure(const PlanContext& ctx, const Layout& layout,
                                        const std::vector<PlacedObject>& extra,
                                        const std::vector<AnnotatedInstance>& inst,
                                        const std::vector<int>& targets, const Camera& cam,
                                        int coarse = 1);

// The planners (generator/scene_plan.h says what each mode does); the
// appearances are drawn after them (PlanScene).
PlannedScene PlanStatic(const PlanContext& ctx, int scene_id);
PlannedScene PlanPerView(const PlanContext& ctx, int scene_id);

}  // namespace occ::planner
