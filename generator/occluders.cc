// Occluder draws of per-view scenes (generator/occluders.h).
#include "generator/occluders.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "scenes/collision.h"

namespace occ::planner {

PlacedObject OccluderAt(const LibraryModel& m, int model, double yaw, const Eigen::Vector2d& xy) {
  PlacedObject o;
  o.model = model;
  o.role = Role::kOccluder;
  o.annotated = false;
  o.R_m2w = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  o.t_m2w = Eigen::Vector3d(xy.x(), xy.y(), 0);
  o.mvee_w = TransformEllipsoid(m.mvee, o.R_m2w, o.t_m2w);
  return o;
}

bool ClearOf(const Ellipsoid& e, const std::vector<Ellipsoid>& placed) {
  for (const Ellipsoid& other : placed)
    if (EllipsoidsOverlap(e, other, 1e-3)) return false;
  return true;
}

std::vector<PlacedObject> DrawOccluders(const PlanContext& ctx, const Layout& layout,
                                        const std::vector<int>& models, const Camera& cam,
                                        int target_obj, Rng* rng) {
  std::vector<PlacedObject> out;
  const PlacedObject& target = layout.objects[target_obj];
  const Eigen::Vector3d eye = cam.Centre();
  Eigen::Vector2d to_cam = (eye - target.mvee_w.center).head<2>();
  const double dist = to_cam.norm();
  to_cam = dist > 1e-9 ? Eigen::Vector2d(to_cam / dist) : Eigen::Vector2d(1, 0);
  const Eigen::Vector2d side(-to_cam.y(), to_cam.x());
  std::vector<Ellipsoid> placed = AllMvees(layout, {});
  for (size_t k = 0; k < models.size(); ++k) {
    const LibraryModel* m = ctx.models->models[models[k]].get();
    const double r_o = m->mvee.axes.x(), r_t = target.mvee_w.axes.x();
    for (int attempt = 0; attempt < 40; ++attempt) {
      Eigen::Vector2d xy;
      if (k == 0) {
        const double d = rng->Uniform(r_t + r_o, std::max(r_t + r_o, 0.5 * dist));
        const double l = rng->Uniform(-1.2, 1.2) * (r_t + r_o);
        xy = target.mvee_w.center.head<2>() + d * to_cam + l * side;
      } else {
        const double R = ctx.config->layout.table.radius_mm;
        const double a = rng->Uniform(0, 2 * 3.14159265358979323846);
        const double r = R * std::sqrt(rng->Uniform());
        xy = Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
      }
      const double yaw = rng->Uniform(0, 2 * 3.14159265358979323846);
      const PlacedObject o = OccluderAt(*m, static_cast<int>(k), yaw, xy);
      if (NormalisedRadiusSquared(o.mvee_w, eye) <= 1 || !ClearOf(o.mvee_w, placed)) continue;
      placed.push_back(o.mvee_w);
      out.push_back(o);
      break;
    }
  }
  return out;
}

std::vector<int> RedrawnOccluderModels(const PlanContext& ctx, int scene_id, int view,
                                       uint64_t index) {
  const GeneratorConfig& c = *ctx.config;
  Rng rng = StreamRng(c.seed, scene_id, view, Stream::kAimedOccluderModels, index);
  std::vector<int> out;
  for (size_t g = 0; g < c.objects.size(); ++g) {
    const ObjectGroup& group = c.objects[g];
    if (group.role != Role::kDistractor) continue;
    const int n = static_cast<int>(rng.UniformInt(group.count.first, group.count.second));
    for (int k = 0; k < n; ++k) {
      const auto& pool = ctx.models->group_models[g];
      const auto& variants = pool[rng.UniformInt(0, pool.size() - 1)];
      out.push_back(variants[rng.UniformInt(0, variants.size() - 1)]);
    }
  }
  return out;
}

AimedGroup DrawAimedGroup(const PlanContext& ctx, const Layout& layout,
                          const std::vector<int>& models, const Camera& cam, int target_obj,
                          Rng* rng) {
  AimedGroup g;
  const PlacedObject& target = layout.objects[target_obj];
  const Eigen::Vector3d eye = cam.Centre();
  Eigen::Vector2d to_cam = (eye - target.mvee_w.center).head<2>();
  const double dist = to_cam.norm();
  g.to_cam = dist > 1e-9 ? Eigen::Vector2d(to_cam / dist) : Eigen::Vector2d(1, 0);
  g.side = Eigen::Vector2d(-g.to_cam.y(), g.to_cam.x());
  g.origin = target.mvee_w.center.head<2>();
  const double r_t = target.mvee_w.axes.x();
  double r_max = 0;
  for (int m : models) r_max = std::max(r_max, ctx.models->models[m]->mvee.axes.x());
  g.unit = r_t + r_max;
  // The members stand in a row across the line of sight at about one
  // distance from the target, side by side (their MVEE discs apart), so
  // that together they can hide all of it.
  // Table-top occluders hide most when close to the target (a low one
  // nearer the camera hides less of it), so the row's distance is drawn
  // mostly near; members step back from there until clear.
  const double u = rng->Uniform();
  const double d0 = 0.5 * r_t + u * u * std::max(0.0, 0.5 * dist - 0.5 * r_t);
  double l = 0;
  for (size_t k = 0; k < models.size(); ++k) {
    const double r_o = ctx.models->models[models[k]]->mvee.axes.x();
    AimedGroup::Member mb;
    mb.model = static_cast<int>(k);
    if (k > 0) l += g.members.back().r + r_o + rng->Uniform(0, 0.3) * r_o;
    mb.r = r_o;
    mb.d = d0 + rng->Uniform(-0.25, 0.25) * r_o;
    mb.l = l;
    mb.yaw = rng->Uniform(0, 2 * 3.14159265358979323846);
    g.members.push_back(mb);
  }
  for (AimedGroup::Member& mb : g.members) mb.l -= 0.5 * l;  // centred on the line
  g.half_width = 0.5 * l + r_max;
  return g;
}

std::vector<PlacedObject> PlaceAimedGroup(const PlanContext& ctx, const Layout& layout,
                                          const std::vector<int>& models, const Camera& cam,
                                          const AimedGroup& g, double shift) {
  std::vector<PlacedObject> out;
  std::vector<Ellipsoid> placed = AllMvees(layout, {});
  const Eigen::Vector3d eye = cam.Centre();
  for (const AimedGroup::Member& mb : g.members) {
    const LibraryModel* m = ctx.models->models[models[mb.model]].get();
    // From its place in the row, a member steps away from the target (5 %
    // of its size at a time) until it meets nothing.
    for (int step = 0; step < 40; ++step) {
      const double d = mb.d + 0.05 * step * mb.r;
      const Eigen::Vector2d xy = g.origin + d * g.to_cam + (mb.l + shift) * g.side;
      const PlacedObject o = OccluderAt(*m, mb.model, mb.yaw, xy);
      if (NormalisedRadiusSquared(o.mvee_w, eye) <= 1) break;  // nearer the camera: no use
      if (!ClearOf(o.mvee_w, placed)) continue;
      placed.push_back(o.mvee_w);
      out.push_back(o);
      break;
    }
  }
  return out;
}

}  // namespace occ::planner
