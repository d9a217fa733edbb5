// The models a dataset's config can place (ModelSet: every model with its
// obj_id, the per-group pools, the canopy's leaf) and their renderer
// handles (RenderModels), for the scene planner and the frame writer.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "generator/config.h"
#include "renderer/renderer.h"
#include "scenes/layout.h"
#include "scenes/model_library.h"

namespace occ {

// The dataset's models: every model a config can place, with its obj_id.
struct ModelSet {
  std::vector<std::shared_ptr<const LibraryModel>> models;  // obj_id = index + 1
  // Per config group: per pool entry, the variants' indices into `models`.
  std::vector<std::vector<std::vector<int>>> group_models;
  std::shared_ptr<const LibraryModel> leaf;  // canopy leaves, or null
};

// Loads (through `library`) every model of the config's groups: a procedural
// model with vary_shape in its shape variants 1 to 4, a model named twice
// once. A model that cannot be loaded is bad input naming the config and the
// group's field (objects[g].model) as `origin` says.
ModelSet ResolveModels(const GeneratorConfig& config, const ConfigOrigin& origin,
                       ModelLibrary* library);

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

}  // namespace occ
