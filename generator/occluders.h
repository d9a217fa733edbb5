// Occluders of per-view scenes (visibility mode per-view, generator/
// scene_plan.h): unannotated objects standing on the table between the
// camera and a target, drawn afresh for each view. Inside the planner, as
// generator/internal/plan_internal.h.
#pragma once

#include <vector>

#include "generator/internal/plan_internal.h"

namespace occ::planner {

// An unannotated occluder standing on the table at xy, turned by yaw;
// `model` is its position in the caller's list of occluder models.
PlacedObject OccluderAt(const LibraryModel& m, int model, double yaw, const Eigen::Vector2d& xy);

// True when `e` meets none of `placed`.
bool ClearOf(const Ellipsoid& e, const std::vector<Ellipsoid>& placed);

// One independent draw: the occluders (`models`, indices into ctx.models)
// rest on the table between the camera and the layout's object
// `target_obj` (the first one aimed at it, the others anywhere in the
// table's disc), their MVEEs clear of every other object's. Those that find
// no clear place in 40 tries are left out. PlacedObject::model is the
// position in `models`.
std::vector<PlacedObject> DrawOccluders(const PlanContext& ctx, const Layout& layout,
                                        const std::vector<int>& models, const Camera& cam,
                                        int target_obj, Rng* rng);

// Occluder models drawn afresh for view `view` of a per-view scene
// (Stream::kAimedOccluderModels, draw `index`), as DrawItems draws a
// scene's distractors: a count from each distractor group's range, each a
// model of its pool.
std::vector<int> RedrawnOccluderModels(const PlanContext& ctx, int scene_id, int view,
                                       uint64_t index);

// The fallback of per-view visibility, for ranges that independent draws
// rarely hit (narrow bins, or more occlusion than one occluder gives): every
// occluder is aimed at the target, as a group in front of it, and the
// group slides sideways along a line across the camera's view of the target.
// Sliding it changes the target's visibility continuously (from unoccluded
// at either end to the group's most at the middle), so a bracket of the
// range found on a grid of shifts is bisected until the measured visibility
// falls inside it (plan_per_view.cc).
struct AimedGroup {
  struct Member {
    int model = 0;                        // position in the models list
    double d = 0, l = 0, yaw = 0, r = 0;  // r: the MVEE's largest semi-axis
  };
  std::vector<Member> members;
  Eigen::Vector2d origin, to_cam, side;
  double unit = 1;        // r_t + the largest r_o
  double half_width = 0;  // of the row, to the outer members' far sides
};

AimedGroup DrawAimedGroup(const PlanContext& ctx, const Layout& layout,
                          const std::vector<int>& models, const Camera& cam, int target_obj,
                          Rng* rng);

// The group shifted by `shift` (mm along g.side); members whose MVEE would
// meet another object's or hold the camera are left out.
std::vector<PlacedObject> PlaceAimedGroup(const PlanContext& ctx, const Layout& layout,
                                          const std::vector<int>& models, const Camera& cam,
                                          const AimedGroup& g, double shift);

}  // namespace occ::planner
