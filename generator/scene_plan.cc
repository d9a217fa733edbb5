// Planning a scene: the planner of the config's visibility mode
// (plan_static.cc, plan_per_view.cc), then the appearances of what it
// placed.
#include "generator/scene_plan.h"

#include "generator/internal/plan_internal.h"

namespace occ {
namespace {

// The group of config.objects with role `role` whose pool holds model m.
const ObjectGroup* GroupOf(const PlanContext& ctx, const LibraryModel* m, Role role) {
  const GeneratorConfig& c = *ctx.config;
  for (size_t g = 0; g < c.objects.size(); ++g) {
    if (c.objects[g].role != role) continue;
    for (const std::vector<int>& variants : ctx.models->group_models[g])
      for (int i : variants)
        if (ctx.models->models[i].get() == m) return &c.objects[g];
  }
  return nullptr;
}

// One instance's appearance (generator/config.h AppearanceConfig);
// size_mm scales the texture's period.
Appearance DrawAppearance(const AppearanceConfig& a, double size_mm, Rng* rng) {
  Appearance out;
  out.mix = static_cast<float>(rng->Uniform(a.color_mix.first, a.color_mix.second));
  for (int k = 0; k < 3; ++k) out.color[k] = static_cast<float>(rng->Uniform(0.05, 0.95));
  out.texture = static_cast<float>(rng->Uniform(a.texture.first, a.texture.second));
  out.texture_period_mm = static_cast<float>(size_mm * rng->Uniform(0.08, 0.4));
  out.texture_seed = rng->Next();
  return out;
}

bool RandomisesAppearance(const GeneratorConfig& c) {
  bool any = !c.plane_appearance.IsDefault() || !c.leaf_appearance.IsDefault();
  for (const ObjectGroup& g : c.objects) any |= !g.appearance.IsDefault();
  return any;
}

constexpr double kPlaneTextureSizeMm = 200;  // the plane's texture: period 16 to 80 mm

void DrawAppearances(const PlanContext& ctx, PlannedScene* scene) {
  const GeneratorConfig& c = *ctx.config;
  if (!RandomisesAppearance(c)) return;
  const Layout& L = scene->layout;
  const uint64_t s = static_cast<uint64_t>(scene->scene_id);
  // Role kOccluder in a layout: the canopy's leaves; in a view's extras:
  // the distractor groups' models.
  auto draw = [&](const LibraryModel* m, Role role, Rng* rng) {
    if (role == Role::kOccluder) {
      if (m == ctx.models->leaf.get() && !c.leaf_appearance.IsDefault())
        return DrawAppearance(c.leaf_appearance, c.leaf_size_mm, rng);
      role = Role::kDistractor;
    }
    const ObjectGroup* g = GroupOf(ctx, m, role);
    return g && !g->appearance.IsDefault() ? DrawAppearance(g->appearance, g->size_mm, rng)
                                           : Appearance();
  };
  for (size_t i = 0; i < L.objects.size(); ++i) {
    Rng rng = StreamRng(c.seed, s, 0, Stream::kObjectAppearance, i);
    scene->appearance.push_back(draw(L.models[L.objects[i].model], L.objects[i].role, &rng));
  }
  if (!c.plane_appearance.IsDefault()) {
    Rng rng = StreamRng(c.seed, s, 0, Stream::kPlaneAppearance);
    scene->plane_appearance = DrawAppearance(c.plane_appearance, kPlaneTextureSizeMm, &rng);
  }
  for (PlannedView& view : scene->views) {
    for (size_t k = 0; k < view.extra.size(); ++k) {
      Rng rng = StreamRng(c.seed, s, view.candidate, Stream::kExtraAppearance, k);
      view.extra_appearance.push_back(draw(L.models[view.extra[k].model], Role::kOccluder, &rng));
    }
  }
}

}  // namespace

PlannedScene PlanScene(const PlanContext& ctx, int scene_id) {
  PlannedScene scene = ctx.config->visibility.mode == VisibilityMode::kPerView
                           ? planner::PlanPerView(ctx, scene_id)
                           : planner::PlanStatic(ctx, scene_id);
  DrawAppearances(ctx, &scene);
  return scene;
}

}  // namespace occ
