#include "scenes/bundled_models.h"

#include "geometry/error.h"
#include "scenes/mesh_loader.h"
#include "scenes/procedural.h"

namespace occ {

std::string DefaultModelsDir() { return "/usr/share/assimp/models"; }

const std::vector<BundledModel>& BundledModels() {
  static const std::vector<BundledModel> kModels = {
      {"duck", "Collada/duck.dae"},
      {"spider", "OBJ/spider.obj"},
      {"teapot", "Collada/teapot_instancenodes.DAE"},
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
    return LoadModel(models_dir + "/" + m.path);
  }
  std::string names;
  for (const BundledModel& m : BundledModels())
    names += (names.empty() ? "" : ", ") + m.name;
  throw BadInput("", "model", "unknown bundled model '" + name +
                                  "' (expected one of: " + names + ")");
}

}  // namespace occ
