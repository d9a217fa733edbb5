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
// When the range cannot be met: occ::Error kBadInput naming the config file,
// the field "visibility.range", the scene, the range and what was reached.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "generator/annotate.h"
#include "generator/config.h"
#include "renderer/renderer.h"
#include "scenes/layout.h"

namespace occ {

// The dataset's models: every model a config can place, with its obj_id.
struct ModelSet {
  std::vector<std::shared_ptr<const LibraryModel>> models;  // obj_id = index + 1
  // Per config group: per pool entry, the variants' indices into `models`.
  std::vector<std::vector<std::vector<int>>> group_models;
  std::shared_ptr<const LibraryModel> leaf;  // canopy leaves, or null
};

ModelSet ResolveModels(const GeneratorConfig& config, const std::string& file,
                       ModelLibrary* library);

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
  // ground plane's. Drawn from Purpose::kMaterial streams: instance i of
  // the layout (seed, scene, 0, i), the plane (seed, scene, 0, 2^32), extra
  // k of view v (seed, scene, v, 2^33 + k).
  std::vector<Appearance> appearance;
  Appearance plane_appearance;
};

// Renderer models for library models and static meshes, added once.
class RenderModels {
 public:
  explicit RenderModels(Renderer* renderer) : renderer_(renderer) {}
  // One handle per material part (textures kept): unannotated geometry.
  const std::vector<int>& Handles(const LibraryModel* model);
  // The handle of the model's merged mesh (LibraryModel::mesh): what an
  // annotated instance of a model of several parts is drawn with.
  int Merged(const LibraryModel* model);
  int Static(const TriangleMesh* mesh);
  // Instances of a layout plus per-view extras (labels = inst_ids), with
  // the appearances of PlannedScene and PlannedView where given (a null or
  // empty list: the models' own colours).
  std::vector<RenderInstance> Instances(const Layout& layout,
                                        const std::vector<PlacedObject>& extra,
                                        const std::vector<Appearance>* appearance = nullptr,
                                        const std::vector<Appearance>* extra_appearance = nullptr,
                                        const Appearance* plane_appearance = nullptr);

 private:
  Renderer* renderer_;
  std::map<const LibraryModel*, std::vector<int>> handles_;
  std::map<const LibraryModel*, int> merged_;
  std::map<std::string, int> static_keys_;
};

struct PlanContext {
  const GeneratorConfig* config = nullptr;
  std::string file;  // config source, for errors
  const ModelSet* models = nullptr;
  Renderer* renderer = nullptr;
  RenderModels* render_models = nullptr;
};

// The K of every view (scenes/trajectory.h's IntrinsicsFromFov of the
// config's width, height and hfov_deg): no view's K differs from it.
Eigen::Matrix3d ConfigIntrinsics(const GeneratorConfig& config);

// Plans scene `scene_id`. Leaves the renderer's layout unspecified.
PlannedScene PlanScene(const PlanContext& ctx, int scene_id);

}  // namespace occ
