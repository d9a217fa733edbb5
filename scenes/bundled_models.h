// The bundled models: four real meshes from Debian's assimp-testmodels
// (nobody here wrote them) and two procedural ones of our own.
#pragma once

#include <string>
#include <vector>

#include "scenes/mesh.h"

namespace occ {

struct BundledModel {
  std::string name;  // duck, spider, teapot, wuson, fruit, cup
  std::string path;  // file under models_dir, or "procedural:NAME"
  int part = -1;     // use only this part of the file (-1: all parts)
};

// Where assimp-testmodels installs its files.
std::string DefaultModelsDir();

const std::vector<BundledModel>& BundledModels();

// Loads a bundled model by name (throws occ::Error kBadInput for an unknown
// name or a missing file, naming it).
Model LoadBundledModel(const std::string& name, const std::string& models_dir = DefaultModelsDir());

}  // namespace occ
