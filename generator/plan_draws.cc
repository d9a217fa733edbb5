// The draws and measurements the planners share (generator/internal/plan_internal.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "generator/internal/plan_internal.h"
#include "scenes/collision.h"
#include "scenes/trajectory.h"
#include "util/error.h"

namespace occ {

Eigen::Matrix3d ConfigIntrinsics(const GeneratorConfig& config) {
  return IntrinsicsFromFov(config.width, config.height, config.hfov_deg * planner::kDeg);
}

namespace planner {
namespace {

std::vector<std::string> ImagesIn(const PlanContext& ctx, const std::string& folder) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".PNG" || ext == ".JPG" ||
        ext == ".exr" || ext == ".tif")
      out.push_back(e.path().string());
  }
  if (ec || out.empty())
    throw ctx.Bad("background.folder", "no images (png, jpg) in '" + folder + "'");
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

[[noreturn]] void Rethrow(const PlanContext& ctx, const Error& e, const std::string& prefix) {
  if (!e.file().empty() || e.kind() != Error::Kind::kBadInput) throw e;
  const std::string field =
      e.field().rfind(prefix, 0) == 0 || prefix.empty() ? e.field() : prefix + e.field();
  throw ctx.Bad(field, e.message());
}

Layout Place(const PlanContext& ctx, const std::vector<LayoutItem>& items, Rng* rng) {
  try {
    LayoutParams params = ctx.config->layout;
    params.canopy.leaf = ctx.models->leaf.get();
    return MakeLayout(items, params, rng);
  } catch (const Error& e) {
    Rethrow(ctx, e, "");
  }
}

std::vector<LayoutItem> DrawItems(const PlanContext& ctx, int scene_id, bool distractors_as_items,
                                  std::vector<int>* distractor_models) {
  const GeneratorConfig& c = *ctx.config;
  Rng rng = StreamRng(c.seed, scene_id, 0, Stream::kSceneObjects);
  // Count per model index, in first-drawn order, then grouped into items.
  std::vector<std::pair<int, Role>> order;
  std::map<std::pair<int, int>, int> counts;
  for (size_t g = 0; g < c.objects.size(); ++g) {
    const ObjectGroup& group = c.objects[g];
    const int n = static_cast<int>(rng.UniformInt(group.count.first, group.count.second));
    for (int k = 0; k < n; ++k) {
      const auto& pool = ctx.models->group_models[g];
      const auto& variants = pool[rng.UniformInt(0, pool.size() - 1)];
      const int model = variants[rng.UniformInt(0, variants.size() - 1)];
      if (group.role == Role::kDistractor && !distractors_as_items) {
        distractor_models->push_back(model);
        continue;
      }
      const auto key = std::make_pair(model, static_cast<int>(group.role));
      if (counts[key]++ == 0) order.emplace_back(model, group.role);
    }
  }
  std::vector<LayoutItem> items;
  for (const auto& [model, role] : order) {
    LayoutItem item;
    item.model = ctx.models->models[model].get();
    item.count = counts[{model, static_cast<int>(role)}];
    item.role = role;
    items.push_back(item);
  }
  return items;
}

Light DrawLight(const LightConfig& lc, Rng* rng) {
  Light l;
  const double el = rng->Uniform(lc.elevation_deg.first, lc.elevation_deg.second) * kDeg;
  const double az = rng->Uniform(0, 2 * 3.14159265358979323846);
  // direction_w is the direction the light travels (from the sky down).
  l.direction_w =
      -Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const double I = rng->Uniform(lc.intensity.first, lc.intensity.second);
  Eigen::Vector3f c;
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<float>(I * (1 + rng->Uniform(-lc.color_jitter, lc.color_jitter)));
  l.color = c;
  // A range of ambients is drawn after the rest (a fixed one draws nothing).
  const double ambient = lc.ambient.first == lc.ambient.second
                             ? lc.ambient.first
                             : rng->Uniform(lc.ambient.first, lc.ambient.second);
  l.ambient = Eigen::Vector3f::Constant(static_cast<float>(ambient));
  return l;
}

Background DrawBackground(const PlanContext& ctx, Rng* rng) {
  const BackgroundConfig& bc = ctx.config->background;
  Background b;
  b.kind = bc.kind;
  const float j = static_cast<float>(rng->Uniform(-bc.color_jitter, bc.color_jitter));
  b.color = (bc.color + Eigen::Vector3f::Constant(j)).cwiseMax(0.f).cwiseMin(1.f);
  b.color2 = (b.color * 0.6f).cwiseMax(0.f);
  b.pattern_seed = rng->Next();
  if (bc.kind == Background::Kind::kImage) {
    const auto images = ImagesIn(ctx, bc.folder);
    b.image_path = images[rng->UniformInt(0, images.size() - 1)];
  }
  if (bc.random_color) {  // drawn after the rest: the draws above keep their values
    for (int k = 0; k < 3; ++k) b.color[k] = static_cast<float>(rng->Uniform(0.05, 0.95));
    for (int k = 0; k < 3; ++k) b.color2[k] = static_cast<float>(rng->Uniform(0.05, 0.95));
  }
  return b;
}

std::vector<Camera> DrawCameras(const PlanContext& ctx, int scene_id, int attempt, int count,
                                const Eigen::Vector3d& target) {
  const GeneratorConfig& c = *ctx.config;
  const CameraConfig& cc = c.camera;
  Rng rng = StreamRng(c.seed, scene_id, attempt, Stream::kTrajectory);
  const Eigen::Matrix3d K = ConfigIntrinsics(c);
  Eigen::Vector3d look = target;
  if (cc.look_at_offset_mm > 0)
    look += Eigen::Vector3d(rng.Normal(), rng.Normal(), 0.3 * rng.Normal()) * cc.look_at_offset_mm;
  const double radius = rng.Uniform(cc.radius_mm.first, cc.radius_mm.second);
  try {
    if (cc.trajectory == "orbit") {
      OrbitParams p;
      p.target = look;
      p.radius_mm = radius;
      p.elevation_rad = rng.Uniform(cc.elevation_deg.first, cc.elevation_deg.second) * kDeg;
      p.views = count;
      p.start_azimuth_rad = rng.Uniform(0, 2 * 3.14159265358979323846);
      p.arc_rad = cc.arc_deg * kDeg;
      p.jitter = cc.jitter;
      return OrbitTrajectory(p, K, &rng);
    }
    HemisphereParams p;
    p.target = look;
    p.radius_mm = radius;
    p.min_elevation_rad = cc.elevation_range_deg.first * kDeg;
    p.max_elevation_rad = cc.elevation_range_deg.second * kDeg;
    p.views = count;
    p.jitter = cc.jitter;
    return HemisphereTrajectory(p, K, &rng);
  } catch (const Error& e) {
    Rethrow(ctx, e, "camera.");
  }
}

Camera RedrawnCamera(const PlanContext& ctx, int scene_id, int view, Stream stream, uint64_t index,
                     const Eigen::Vector3d& target) {
  const GeneratorConfig& c = *ctx.config;
  const CameraConfig& cc = c.camera;
  Rng rng = StreamRng(c.seed, scene_id, view, stream, index);
  HemisphereParams p;
  p.target = target;
  if (cc.look_at_offset_mm > 0)
    p.target +=
        Eigen::Vector3d(rng.Normal(), rng.Normal(), 0.3 * rng.Normal()) * cc.look_at_offset_mm;
  p.radius_mm = rng.Uniform(cc.radius_mm.first, cc.radius_mm.second);
  const std::pair<double, double> el =
      cc.trajectory == "orbit" ? cc.elevation_deg : cc.elevation_range_deg;
  p.min_elevation_rad = el.first * kDeg;
  p.max_elevation_rad = el.second * kDeg;
  p.jitter = cc.jitter;
  try {
    return RandomHemisphereView(p, IntrinsicsFromFov(c.width, c.height, c.hfov_deg * kDeg), &rng);
  } catch (const Error& e) {
    Rethrow(ctx, e, "camera.");
  }
}

void CheckCameras(const PlanContext& ctx, int scene_id, const std::vector<Camera>& cams,
                  const std::vector<Ellipsoid>& solids) {
  for (size_t v = 0; v < cams.size(); ++v) {
    if (auto hit = CameraInsideEllipsoid(cams[v], solids)) {
      throw ctx.Bad("camera.radius_mm", "scene " + std::to_string(scene_id) +
                                            ": the camera of view " + std::to_string(v) +
                                            " is inside object " + std::to_string(*hit) +
                                            " (its MVEE); move the cameras further out");
    }
  }
}

std::vector<Ellipsoid> AllMvees(const Layout& layout, const std::vector<PlacedObject>& extra) {
  std::vector<Ellipsoid> out;
  for (const PlacedObject& o : layout.objects) out.push_back(o.mvee_w);
  for (const PlacedObject& o : extra) out.push_back(o.mvee_w);
  return out;
}

std::vector<AnnotatedInstance> Annotated(const Layout& layout, const ModelSet& models) {
  std::vector<AnnotatedInstance> out;
  for (const PlacedObject& o : layout.objects) {
    if (!o.annotated) continue;
    AnnotatedInstance a;
    a.inst_id = static_cast<int>(out.size());
    const LibraryModel* m = layout.models[o.model];
    for (size_t k = 0; k < models.models.size(); ++k)
      if (models.models[k].get() == m) a.obj_id = static_cast<int>(k) + 1;
    a.R_m2w = o.R_m2w;
    a.t_m2w = o.t_m2w;
    a.mvee_w = o.mvee_w;
    out.push_back(a);
  }
  return out;
}

std::vector<int> TargetPositions(const Layout& layout) {
  std::vector<int> out;
  int g = 0;
  for (const PlacedObject& o : layout.objects) {
    if (!o.annotated) continue;
    if (o.role == Role::kTarget) out.push_back(g);
    ++g;
  }
  return out;
}

TargetCheck CheckTargets(const VisibilityConfig& vc, const std::vector<int>& targets,
                         const std::vector<InstanceVisibility>& vis) {
  TargetCheck t;
  for (int g : targets) {
    const InstanceVisibility& v = vis[g];
    t.lo = std::min(t.lo, v.visib_fract);
    t.hi = std::max(t.hi, v.visib_fract);
    if (!v.has_ellipse || v.visib_fract < vc.min || v.visib_fract > vc.max ||
        v.px_count_visib < vc.min_visible_px)
      t.ok = false;
  }
  return t;
}

std::string RangeText(const VisibilityConfig& vc) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "[%.3g, %.3g]", vc.min, vc.max);
  return buf;
}

std::vector<InstanceVisibility> Measure(const PlanContext& ctx, const Layout& layout,
                                        const std::vector<PlacedObject>& extra,
                                        const std::vector<AnnotatedInstance>& inst,
                                        const std::vector<int>& targets, const Camera& cam,
                                        int coarse) {
  std::vector<RenderInstance> ri = ctx.render_models->Instances(layout, extra);
  for (RenderInstance& r : ri)
    if (r.label >= 0 && std::find(targets.begin(), targets.end(), r.label) == targets.end())
      r.label = -1;
  ctx.renderer->SetLayout(ri);
  ViewSpec spec;
  spec.camera = cam;
  spec.width = ctx.config->width;
  spec.height = ctx.config->height;
  if (coarse > 1) {
    spec.width = std::max(8, spec.width / coarse);
    spec.height = std::max(8, spec.height / coarse);
    const double sx = double(spec.width) / ctx.config->width;
    const double sy = double(spec.height) / ctx.config->height;
    // Pixel centres: u' + 0.5 = (u + 0.5) * sx.
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
    S(0, 0) = sx;
    S(1, 1) = sy;
    S(0, 2) = 0.5 * sx - 0.5;
    S(1, 2) = 0.5 * sy - 0.5;
    spec.camera.K = S * cam.K;
  }
  spec.want_rgb = false;
  spec.want_amodal = true;
  spec.labelled_region_only = true;  // only the targets are labelled
  return MeasureVisibility(ctx.renderer->Render(spec), cam, inst);
}

}  // namespace planner
}  // namespace occ
