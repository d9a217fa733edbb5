// Planning one scene: its objects, layout, cameras, lights and the views
// kept under the visibility control (SPEC section 2: every draw is a pure
// function of (seed, scene, view, purpose)).
//
// Visibility modes:
//  - none: the trajectory's views as drawn.
//  - sequence: a static scene; candidate views (views x candidates_factor)
//    are drawn along the trajectory and a view is kept only when every target
//    has a GT ellipse and its visibility lies in the range; when too few
//    qualify the layout is redrawn (up to max_layouts times). The kept views
//    are thinned evenly to `views`, keeping their order along the sequence.
//  - per-view: training style; the distractors become occluders redrawn for
//    each image (resting on the table between the camera and a target) until
//    every target's visibility falls in the range (up to max_tries draws).
// When the range cannot be met: occ::Error kBadInput naming the config file
// and the field "visibility.range" (or the option that set the range,
// generator/config.h ConfigOrigin), the scene, the range and what was
// reached.
//
// The planner's files: plan_models (the models and their renderer
// handles), plan_draws (what both planners draw and measure: objects,
// layout, cameras, lights, backgrounds, visibility), occluders (per-view
// occluder draws and the aimed fallback), plan_static, plan_per_view, and
// streams (every random sub-stream by name).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "generator/annotate.h"
#include "generator/config.h"
#include "generator/plan_models.h"
#include "renderer/renderer.h"
#include "scenes/layout.h"
#include "util/error.h"

namespace occ {

struct PlannedView {
  Camera camera;
  Light light;
  Background background;
  // Per-view occluders (per-view mode), unannotated, on top of the layout.
  std::vector<PlacedObject> extra;
  // Appearance of each extra (drawn per view), or empty: the models' own.
  std::vector<Appearance> extra_appearance;
  int candidate = 0;  // index along the candidate sequence
};

struct PlannedScene {
  int scene_id = 0;
  Layout layout;
  std::vector<AnnotatedInstance> instances;  // inst_id order
  std::vector<PlannedView> views;            // im_id order
  // Appearance of each layout object (drawn per scene), or empty when the
  // config randomises none (generator/config.h AppearanceConfig); the
  // ground plane's. Drawn from generator/streams.h kObjectAppearance,
  // kPlaneAppearance and kExtraAppearance.
  std::vector<Appearance> appearance;
  Appearance plane_appearance;
};

struct PlanContext {
  const GeneratorConfig* config = nullptr;
  ConfigOrigin origin;  // where the config's fields came from, for errors
  const ModelSet* models = nullptr;
  Renderer* renderer = nullptr;
  RenderModels* render_models = nullptr;
  // Bad input about the config's `field`, naming where it came from.
  Error Bad(const std::string& field, const std::string& message) const {
    return origin.Bad(field, message);
  }
};

// The K of every view (scenes/trajectory.h's IntrinsicsFromFov of the
// config's width, height and hfov_deg): no view's K differs from it.
Eigen::Matrix3d ConfigIntrinsics(const GeneratorConfig& config);

// Plans scene `scene_id`. Leaves the renderer's layout unspecified.
PlannedScene PlanScene(const PlanContext& ctx, int scene_id);

}  // namespace occ
