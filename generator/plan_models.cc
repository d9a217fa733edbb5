#include "generator/plan_models.h"

#include <algorithm>
#include <sstream>

#include "util/error.h"

namespace occ {
namespace {

constexpr int kShapeVariants = 4;  // vary_shape: variants 1..4 per model

}  // namespace

ModelSet ResolveModels(const GeneratorConfig& config, const ConfigOrigin& origin,
                       ModelLibrary* library) {
  ModelSet set;
  for (size_t g = 0; g < config.objects.size(); ++g) {
    const ObjectGroup& group = config.objects[g];
    std::vector<std::vector<int>> pool;
    for (size_t m = 0; m < group.models.size(); ++m) {
      const std::string& source = group.models[m];
      const int variants = group.vary_shape && IsProceduralModel(source) ? kShapeVariants : 1;
      std::vector<int> indices;
      for (int v = 0; v < variants; ++v) {
        ModelSpec spec;
        spec.source = source;
        spec.size_mm = group.size_mm;
        spec.variant = variants > 1 ? v + 1 : 0;
        spec.up = group.up;
        std::shared_ptr<const LibraryModel> model;
        try {
          model = library->Get(spec);
        } catch (const Error& e) {
          const std::string field = "objects[" + std::to_string(g) + "].model" +
                                    (group.models.size() > 1 ? "[" + std::to_string(m) + "]" : "");
          throw origin.Bad(field, e.what());
        }
        // The same model named twice keeps one obj_id.
        auto it = std::find(set.models.begin(), set.models.end(), model);
        if (it == set.models.end()) {
          set.models.push_back(model);
          indices.push_back(static_cast<int>(set.models.size()) - 1);
        } else {
          indices.push_back(static_cast<int>(it - set.models.begin()));
        }
      }
      pool.push_back(indices);
    }
    set.group_models.push_back(pool);
  }
  if (config.layout.kind == LayoutKind::kCanopy && config.layout.canopy.leaves > 0) {
    ModelSpec leaf;
    leaf.source = "leaf";
    leaf.size_mm = config.leaf_size_mm;
    set.leaf = library->Get(leaf);
  }
  return set;
}

const std::vector<int>& RenderModels::Handles(const LibraryModel* model) {
  auto it = handles_.find(model);
  if (it != handles_.end()) return it->second;
  std::vector<int> h;
  for (const TriangleMesh& part : model->parts) h.push_back(renderer_->AddModel(part));
  return handles_[model] = h;
}

int RenderModels::Merged(const LibraryModel* model) {
  auto it = merged_.find(model);
  if (it != merged_.end()) return it->second;
  return merged_[model] = renderer_->AddModel(model->mesh);
}

int RenderModels::Static(const TriangleMesh* mesh) {
  // Keyed by content: statics are rebuilt per scene but usually identical.
  std::ostringstream key;
  key.precision(17);
  for (const auto& p : mesh->positions) key << p.x() << ',' << p.y() << ',' << p.z() << ';';
  for (const auto& t : mesh->triangles) key << t.x() << ',' << t.y() << ',' << t.z() << ';';
  key << mesh->base_color.x() << ',' << mesh->base_color.y() << ',' << mesh->base_color.z();
  auto it = static_keys_.find(key.str());
  if (it != static_keys_.end()) return it->second;
  const int h = renderer_->AddModel(*mesh);
  static_keys_[key.str()] = h;
  return h;
}

std::vector<RenderInstance> RenderModels::Instances(const Layout& layout,
                                                    const std::vector<PlacedObject>& extra,
                                                    const std::vector<Appearance>* appearance,
                                                    const std::vector<Appearance>* extra_appearance,
                                                    const Appearance* plane_appearance) {
  std::vector<RenderInstance> out;
  int inst_id = 0;
  auto add = [&](const PlacedObject& o, bool allow_label, const Appearance* look) {
    const int label = allow_label && o.annotated ? inst_id++ : -1;
    const LibraryModel* model = layout.models[o.model];
    // An annotated model is one instance (one label, one mask): a model of
    // several materials is then its merged mesh (colours, no textures).
    const std::vector<int> handles =
        label >= 0 && model->parts.size() > 1 ? std::vector<int>{Merged(model)} : Handles(model);
    for (int h : handles) {
      RenderInstance ri;
      ri.model = h;
      ri.R_m2w = o.R_m2w;
      ri.t_m2w = o.t_m2w;
      ri.label = label;
      ri.bound = o.mvee_w;
      if (look) ri.appearance = *look;
      out.push_back(ri);
    }
  };
  auto look = [](const std::vector<Appearance>* list, size_t i) -> const Appearance* {
    return list && i < list->size() ? &(*list)[i] : nullptr;
  };
  for (size_t i = 0; i < layout.objects.size(); ++i)
    add(layout.objects[i], true, look(appearance, i));
  for (size_t i = 0; i < extra.size(); ++i) add(extra[i], false, look(extra_appearance, i));
  for (const TriangleMesh& s : layout.statics) {
    RenderInstance ri;
    ri.model = Static(&s);
    if (plane_appearance) ri.appearance = *plane_appearance;
    out.push_back(ri);
  }
  return out;
}

}  // namespace occ
