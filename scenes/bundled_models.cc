#include "scenes/bundled_models.h"

#include "scenes/mesh_loader.h"
#include "scenes/procedural.h"
#include "util/error.h"

namespace occ {

std::string DefaultModelsDir() { return "/usr/share/assimp/models"; }

const std::vector<BundledModel>& BundledModels() {
  static const std::vector<BundledModel> kModels = {
      {"duck", "Collada/duck.dae"},
      {"spider", "OBJ/spider.obj"},
      // The file instances its teapot twice (a node and an instance_node):
      // the bundled model is one teapot.
      {"teapot", "Collada/teapot_instancenodes.DAE", 0},
      {"wuson", "OBJ/WusonOBJ.obj"},
      {"fruit", "procedural:fruit"},
      {"cup", "procedural:cup"},
  };
  return kModels;
}

Model LoadBundledModel(const std::string& name, const std::string& models_dir) {
  for (const BundledModel& m : BundledModels()) {
    if (m.name != name) continue;
    if (m.path == "procedural:fruit") return MakeFruit();
    if (m.path == "procedural:cup") return MakeCup();
    Model model = LoadModel(models_dir + "/" + m.path);
    if (m.part >= 0 && m.part < static_cast<int>(model.parts.size())) {
      TriangleMesh keep = std::move(model.parts[m.part]);
      model.parts.clear();
      model.parts.push_back(std::move(keep));
    }
    return model;
  }
  std::string names;
  for (const BundledModel& m : BundledModels()) names += (names.empty() ? "" : ", ") + m.name;
  throw BadInput("", "model",
                 "unknown bundled model '" + name + "' (expected one of: " + names + ")");
}

}  // namespace occ
