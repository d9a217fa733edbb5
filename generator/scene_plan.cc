#include "generator/scene_plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <Eigen/Geometry>

#include "geometry/error.h"
#include "geometry/random.h"
#include "scenes/collision.h"
#include "scenes/trajectory.h"

namespace occ {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180;
constexpr int kShapeVariants = 4;  // vary_shape: variants 1..4 per model
// Sequence mode: candidates are first traced at 1/kCoarse resolution and
// checked against the range widened by kCoarseSlack.
constexpr int kCoarse = 3;
constexpr double kCoarseSlack = 0.08;
constexpr double kCoarseMargin = 0.02;

}  // namespace

ModelSet ResolveModels(const GeneratorConfig& config, const std::string& file,
                       ModelLibrary* library) {
  ModelSet set;
  for (size_t g = 0; g < config.objects.size(); ++g) {
    const ObjectGroup& group = config.objects[g];
    std::vector<std::vector<int>> pool;
    for (size_t m = 0; m < group.models.size(); ++m) {
      const std::string& source = group.models[m];
      const int variants =
          group.vary_shape && IsProceduralModel(source) ? kShapeVariants : 1;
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
                                    (group.models.size() > 1
                                         ? "[" + std::to_string(m) + "]"
                                         : "");
          throw BadInput(file, field, e.what());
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

std::vector<RenderInstance> RenderModels::Instances(
    const Layout& layout, const std::vector<PlacedObject>& extra,
    const std::vector<Appearance>* appearance,
    const std::vector<Appearance>* extra_appearance, const Appearance* plane_appearance) {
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

Eigen::Matrix3d ConfigIntrinsics(const GeneratorConfig& config) {
  return IntrinsicsFromFov(config.width, config.height, config.hfov_deg * kDeg);
}

namespace {

// Errors from scenes/ name a field but no file: they are about the config.
[[noreturn]] void Rethrow(const PlanContext& ctx, const Error& e,
                          const std::string& prefix) {
  if (!e.file().empty() || e.kind() != Error::Kind::kBadInput) throw e;
  const std::string field =
      e.field().rfind(prefix, 0) == 0 || prefix.empty() ? e.field() : prefix + e.field();
  throw BadInput(ctx.file, field, e.message());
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

std::vector<LayoutItem> DrawItems(const PlanContext& ctx, int scene_id,
                                  bool distractors_as_items,
                                  std::vector<int>* distractor_models) {
  const GeneratorConfig& c = *ctx.config;
  Rng rng(DeriveSeed(c.seed, scene_id, 0, Purpose::kLayout, 0));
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

// Occluder models drawn afresh for view `view` of a per-view scene (redraw
// `redraw` >= 1), as DrawItems draws a scene's distractors: a count from
// each distractor group's range, each a model of its pool.
std::vector<int> RedrawnOccluderModels(const PlanContext& ctx, int scene_id, int view,
                                       int redraw) {
  const GeneratorConfig& c = *ctx.config;
  Rng rng(DeriveSeed(c.seed, scene_id, view, Purpose::kOccluders, (1ull << 32) + redraw));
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

Light DrawLight(const LightConfig& lc, Rng* rng) {
  Light l;
  const double el = rng->Uniform(lc.elevation_deg.first, lc.elevation_deg.second) * kDeg;
  const double az = rng->Uniform(0, 2 * 3.14159265358979323846);
  // direction_w is the direction the light travels (from the sky down).
  l.direction_w = -Eigen::Vector3d(std::cos(el) * std::cos(az),
                                   std::cos(el) * std::sin(az), std::sin(el));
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

std::vector<std::string> ImagesIn(const std::string& folder, const std::string& file) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".PNG" ||
        ext == ".JPG" || ext == ".exr" || ext == ".tif")
      out.push_back(e.path().string());
  }
  if (ec || out.empty())
    throw BadInput(file, "background.folder", "no images (png, jpg) in '" + folder + "'");
  std::sort(out.begin(), out.end());
  return out;
}

Background DrawBackground(const BackgroundConfig& bc, const std::string& file,
                          Rng* rng) {
  Background b;
  b.kind = bc.kind;
  const float j = static_cast<float>(rng->Uniform(-bc.color_jitter, bc.color_jitter));
  b.color = (bc.color + Eigen::Vector3f::Constant(j)).cwiseMax(0.f).cwiseMin(1.f);
  b.color2 = (b.color * 0.6f).cwiseMax(0.f);
  b.pattern_seed = rng->Next();
  if (bc.kind == Background::Kind::kImage) {
    const auto images = ImagesIn(bc.folder, file);
    b.image_path = images[rng->UniformInt(0, images.size() - 1)];
  }
  if (bc.random_color) {  // drawn after the rest: the draws above keep their values
    for (int k = 0; k < 3; ++k) b.color[k] = static_cast<float>(rng->Uniform(0.05, 0.95));
    for (int k = 0; k < 3; ++k) b.color2[k] = static_cast<float>(rng->Uniform(0.05, 0.95));
  }
  return b;
}

std::vector<Camera> DrawCameras(const PlanContext& ctx, int scene_id, int attempt,
                                int count, const Eigen::Vector3d& target) {
  const GeneratorConfig& c = *ctx.config;
  const CameraConfig& cc = c.camera;
  Rng rng(DeriveSeed(c.seed, scene_id, attempt, Purpose::kCamera));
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

// A camera drawn afresh for view `view` of a per-view scene (redraw
// `redraw` >= 1: the aimed fallback's; 2^32 + r: visibility.camera_redraws'): anywhere on the trajectory's cap (for an orbit, the band
// of its elevation range) at a radius of its range, aimed and jittered as
// the trajectory's own views.
Camera RedrawnCamera(const PlanContext& ctx, int scene_id, int view, uint64_t redraw,
                     const Eigen::Vector3d& target) {
  const GeneratorConfig& c = *ctx.config;
  const CameraConfig& cc = c.camera;
  Rng rng(DeriveSeed(c.seed, scene_id, view, Purpose::kCamera, redraw));
  HemisphereParams p;
  p.target = target;
  if (cc.look_at_offset_mm > 0)
    p.target += Eigen::Vector3d(rng.Normal(), rng.Normal(), 0.3 * rng.Normal()) * cc.look_at_offset_mm;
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
      throw BadInput(ctx.file, "camera.radius_mm",
                     "scene " + std::to_string(scene_id) + ": the camera of view " +
                         std::to_string(v) + " is inside object " + std::to_string(*hit) +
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

// Visibility summary of the targets in one view: min and max over targets,
// and whether every target qualifies.
struct TargetCheck {
  bool ok = true;
  double lo = 1, hi = 0;
};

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

// Visibility of the targets (inst_ids `targets`) in one view; the other
// instances still occlude but are traced as unlabelled geometry (no amodal
// pass), and their entries say nothing. With coarse = k > 1 the view is
// traced at 1/k of the resolution (the same field of view), for a cheap
// first look at many candidate views.
std::vector<InstanceVisibility> Measure(const PlanContext& ctx, const Layout& layout,
                                        const std::vector<PlacedObject>& extra,
                                        const std::vector<AnnotatedInstance>& inst,
                                        const std::vector<int>& targets,
                                        const Camera& cam, int coarse = 1) {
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

}  // namespace

namespace {

// An unannotated occluder standing on the table at xy, turned by yaw;
// `model` is its position in the caller's list of occluder models.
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

// Per-view occluders: the distractors rest on the table between the camera
// and a target (the first one is aimed at it, the others anywhere in the
// table's disc), their MVEEs clear of every other object's.
std::vector<PlacedObject> DrawOccluders(const PlanContext& ctx, const Layout& layout,
                                        const std::vector<int>& models,
                                        const Camera& cam, int target_obj, Rng* rng) {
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

// The fallback of per-view visibility, for ranges that independent draws
// rarely hit (narrow bins, or more occlusion than one occluder gives): every
// distractor is aimed at the target, as a group in front of it, and the
// group slides sideways along a line across the camera's view of the target.
// Sliding it changes the target's visibility continuously (from unoccluded
// at either end to the group's most at the middle), so a bracket of the
// range found on a grid of shifts is bisected until the measured visibility
// falls inside it.
struct AimedGroup {
  struct Member {
    int model = 0;  // position in the models list
    double d = 0, l = 0, yaw = 0, r = 0;  // r: the MVEE's largest semi-axis
  };
  std::vector<Member> members;
  Eigen::Vector2d origin, to_cam, side;
  double unit = 1;        // r_t + the largest r_o
  double half_width = 0;  // of the row, to the outer members' far sides
};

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

// The group shifted by `shift` (mm along g.side); members whose MVEE would
// meet another object's or hold the camera are left out.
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

// Slides the group across the target (DrawAimedGroup) until `try_view`
// (visibility measured and checked) accepts a shift: a grid of shifts
// measured coarsely (1/4 of the resolution), each recorded with the side of
// the range its visibility fell on, then bisection at full resolution
// between grid neighbours on opposite sides.
constexpr int kGrid = 13, kBisect = 12, kAimedTries = 3, kCameraRedraws = 24;

template <typename TryView>
bool SlideAimedGroup(const PlanContext& ctx, const Layout& layout, const std::vector<int>& models,
                     const Camera& cam, const AimedGroup& g, const VisibilityConfig& vc,
                     TryView& try_view) {
  if (g.members.empty()) return false;
  auto side_of = [&](const TargetCheck& tc) {
    return tc.lo < vc.min ? -1 : (tc.hi > vc.max ? 1 : 0);
  };
  const double half = g.half_width + g.unit;
  std::vector<std::pair<double, int>> grid;  // shift, -1 below / +1 above / 0 neither
  for (int i = 0; i < kGrid; ++i) {
    const double shift = -half + 2 * half * i / (kGrid - 1);
    TargetCheck tc;
    try_view(PlaceAimedGroup(ctx, layout, models, cam, g, shift), &tc, 4);
    grid.emplace_back(shift, side_of(tc));
  }
  for (size_t i = 0; i + 1 < grid.size(); ++i) {
    if (grid[i].second * grid[i + 1].second != -1) continue;
    double s0 = grid[i].first, s1 = grid[i + 1].first;  // on grid[i]'s side, on the other
    for (int k = 0; k < kBisect; ++k) {
      const double mid = 0.5 * (s0 + s1);
      TargetCheck tc;
      if (try_view(PlaceAimedGroup(ctx, layout, models, cam, g, mid), &tc, 1)) return true;
      const int side = side_of(tc);
      if (side == 0) break;  // in the range but short of visible pixels, or targets split
      (side == grid[i].second ? s0 : s1) = mid;
    }
  }
  return false;
}

PlannedScene PlanPerView(const PlanContext& ctx, int scene_id) {
  const GeneratorConfig& c = *ctx.config;
  const VisibilityConfig& vc = c.visibility;
  std::vector<int> distractors;
  std::vector<LayoutItem> items = DrawItems(ctx, scene_id, false, &distractors);
  Rng layout_rng(DeriveSeed(c.seed, scene_id, 0, Purpose::kLayout, 1));
  PlannedScene scene;
  scene.scene_id = scene_id;
  scene.layout = Place(ctx, items, &layout_rng);
  // Occluder models join the layout's model list so extras can index it.
  const int base = static_cast<int>(scene.layout.models.size());
  for (int m : distractors) scene.layout.models.push_back(ctx.models->models[m].get());
  scene.instances = Annotated(scene.layout, *ctx.models);
  const std::vector<int> targets = TargetPositions(scene.layout);
  int target_obj = 0;
  for (size_t i = 0; i < scene.layout.objects.size(); ++i)
    if (scene.layout.objects[i].role == Role::kTarget) { target_obj = static_cast<int>(i); break; }
  const std::vector<Camera> cams =
      DrawCameras(ctx, scene_id, 0, c.camera.views, ClusterCentre(scene.layout));
  const std::vector<Ellipsoid> solids = AllMvees(scene.layout, {});
  CheckCameras(ctx, scene_id, cams, solids);
  for (size_t v = 0; v < cams.size(); ++v) {
    double best_gap = 1e9, best_lo = 0, best_hi = 0;
    const Camera* cam = &cams[v];
    Camera redrawn;
    // Measures the targets' visibility from *cam with `extra` as the
    // occluders; true (and the view kept) when it lies in the range.
    const std::vector<int>* occ_models = &distractors;  // the occluders' library models
    // With coarse > 1 it only measures (Measure's coarse look) and fills
    // *out: a view is kept on a full-resolution measurement only.
    auto try_view = [&](std::vector<PlacedObject> extra, TargetCheck* out, int coarse) {
      // Extras are numbered by position in *occ_models; the layout's model
      // list holds the scene's distractors from `base` on, then any model
      // that only redrawn occluders use.
      for (PlacedObject& o : extra) {
        if (occ_models == &distractors) {
          o.model = base + o.model;
          continue;
        }
        const LibraryModel* m = ctx.models->models[(*occ_models)[o.model]].get();
        auto& lm = scene.layout.models;
        const auto it = std::find(lm.begin() + base, lm.end(), m);
        o.model = static_cast<int>(it - lm.begin());
        if (it == lm.end()) lm.push_back(m);
      }
      const auto vis = Measure(ctx, scene.layout, extra, scene.instances, targets, *cam, coarse);
      TargetCheck tc = CheckTargets(vc, targets, vis);
      if (coarse > 1) {
        tc.ok = false;
        if (out) *out = tc;
        return false;
      }
      if (out) *out = tc;
      const double gap = std::max({0.0, vc.min - tc.lo, tc.hi - vc.max});
      if (gap < best_gap) { best_gap = gap; best_lo = tc.lo; best_hi = tc.hi; }
      if (!tc.ok) return false;
      PlannedView view;
      view.camera = *cam;
      view.extra = std::move(extra);
      view.candidate = static_cast<int>(v);
      Rng light_rng(DeriveSeed(c.seed, scene_id, v, Purpose::kLight));
      view.light = DrawLight(c.light, &light_rng);
      Rng bg_rng(DeriveSeed(c.seed, scene_id, v, Purpose::kBackground));
      view.background = DrawBackground(c.background, ctx.file, &bg_rng);
      scene.views.push_back(std::move(view));
      return true;
    };
    bool done = false;
    // Without occluders every draw measures the same view: one is enough.
    const int tries = distractors.empty() ? 1 : vc.max_tries;
    for (int t = 0; t < tries && !done; ++t) {
      Rng rng(DeriveSeed(c.seed, scene_id, v, Purpose::kOccluders, t));
      done = try_view(DrawOccluders(ctx, scene.layout, distractors, *cam, target_obj, &rng),
                      nullptr, 1);
    }
    // visibility.camera_redraws: the same draws from cameras drawn afresh.
    for (int r = 1; r <= vc.camera_redraws && !done; ++r) {
      redrawn = RedrawnCamera(ctx, scene_id, static_cast<int>(v), (1ull << 32) + r,
                              ClusterCentre(scene.layout));
      if (CameraInsideEllipsoid(redrawn, solids)) continue;
      cam = &redrawn;
      for (int t = 0; t < tries && !done; ++t) {
        Rng rng(DeriveSeed(c.seed, scene_id, v, Purpose::kOccluders,
                           (2ull << 32) + static_cast<uint64_t>(r) * vc.max_tries + t));
        done = try_view(DrawOccluders(ctx, scene.layout, distractors, *cam, target_obj, &rng),
                        nullptr, 1);
      }
    }
    if (!done) cam = &cams[v];
    // Independent draws missed the range: aim the whole group of occluders
    // and slide it (DrawAimedGroup), from the view's camera and then from
    // redrawn ones. Views the draws above met keep their bytes; an aimed
    // group costs up to kGrid + kBisect measurements.
    const int aimed_tries = std::min(vc.max_tries, kAimedTries);
    std::vector<int> redrawn_models;
    for (int a = 0; a <= kCameraRedraws && !done && !distractors.empty(); ++a) {
      if (a > 0) {
        // From high up a low occluder hides little of the target, and the
        // scene's distractors may all be too low or too small for the
        // range: the view's camera is drawn again, anywhere on the
        // trajectory's cap, and its occluders from the distractor groups.
        redrawn = RedrawnCamera(ctx, scene_id, static_cast<int>(v), a, ClusterCentre(scene.layout));
        if (CameraInsideEllipsoid(redrawn, solids)) continue;
        cam = &redrawn;
        redrawn_models = RedrawnOccluderModels(ctx, scene_id, static_cast<int>(v), a);
        if (redrawn_models.empty()) continue;
        occ_models = &redrawn_models;
      }
      for (int t = 0; t < aimed_tries && !done; ++t) {
        Rng rng(DeriveSeed(c.seed, scene_id, v, Purpose::kAimedOccluders,
                           static_cast<uint64_t>(a) * aimed_tries + t));
        const AimedGroup g = DrawAimedGroup(ctx, scene.layout, *occ_models, *cam, target_obj, &rng);
        done = SlideAimedGroup(ctx, scene.layout, *occ_models, *cam, g, vc, try_view);
      }
    }
    if (!done) {
      char buf[240];
      std::snprintf(buf, sizeof buf,
                    "scene %d, view %zu: no occluder draw in %d tries, nor %d aimed groups from "
                    "each of %d cameras, put every target's visibility in %s (closest: %.3f to "
                    "%.3f)",
                    scene_id, v, vc.max_tries, aimed_tries, kCameraRedraws + 1,
                    RangeText(vc).c_str(), best_lo, best_hi);
      std::string message = buf;
      if (vc.camera_redraws > 0)
        message += "; also tried from " + std::to_string(vc.camera_redraws) +
                   " redrawn cameras (visibility.camera_redraws)";
      throw BadInput(ctx.file, "visibility.range", message);
    }
  }
  return scene;
}

PlannedScene PlanStatic(const PlanContext& ctx, int scene_id) {
  const GeneratorConfig& c = *ctx.config;
  const VisibilityConfig& vc = c.visibility;
  const bool sequence = vc.mode == VisibilityMode::kSequence;
  std::vector<int> unused;
  const std::vector<LayoutItem> items = DrawItems(ctx, scene_id, true, &unused);
  const int candidates = c.camera.views * (sequence ? vc.candidates_factor : 1);
  const int attempts = sequence ? vc.max_layouts : 1;
  int best_kept = -1;
  double best_lo = 1, best_hi = 0;
  for (int a = 0; a < attempts; ++a) {
    Rng layout_rng(DeriveSeed(c.seed, scene_id, a, Purpose::kLayout, 1));
    PlannedScene scene;
    scene.scene_id = scene_id;
    scene.layout = Place(ctx, items, &layout_rng);
    scene.instances = Annotated(scene.layout, *ctx.models);
    const std::vector<Camera> cams =
        DrawCameras(ctx, scene_id, a, candidates, ClusterCentre(scene.layout));
    CheckCameras(ctx, scene_id, cams, AllMvees(scene.layout, {}));
    std::vector<int> kept;
    if (!sequence) {
      for (int v = 0; v < candidates; ++v) kept.push_back(v);
    } else {
      const std::vector<int> targets = TargetPositions(scene.layout);
      double lo = 1, hi = 0;
      // A coarse look at every candidate keeps those near the range ...
      VisibilityConfig loose = vc;
      loose.min = std::max(0.0, vc.min - kCoarseSlack);
      loose.max = std::min(1.0, vc.max + kCoarseSlack);
      loose.min_visible_px = 0;
      VisibilityConfig tight = vc;  // coarse estimate well inside the range
      tight.min = vc.min + kCoarseMargin;
      tight.max = vc.max - kCoarseMargin;
      tight.min_visible_px = 0;
      std::vector<int> near, inside;
      for (int v = 0; v < candidates; ++v) {
        const auto coarse =
            Measure(ctx, scene.layout, {}, scene.instances, targets, cams[v], kCoarse);
        const TargetCheck tl = CheckTargets(loose, targets, coarse);
        lo = std::min(lo, tl.lo);
        hi = std::max(hi, tl.hi);
        if (!tl.ok) continue;
        near.push_back(v);
        if (CheckTargets(tight, targets, coarse).ok) inside.push_back(v);
      }
      // ... then views spread evenly along the sequence are drawn from them
      // (first from those whose coarse estimate lies well inside the range,
      // then from all near it) and checked exactly at full resolution; a
      // view that fails leaves the pool and the spread is drawn again. Only
      // the views kept and the failures pay for a full-resolution check.
      const int N = c.camera.views;
      std::map<int, bool> exact;  // candidate -> passes the exact check
      for (const std::vector<int>* tier : {&inside, &near}) {
        std::vector<int> pool;
        for (int v : *tier)
          if (!exact.count(v) || exact[v]) pool.push_back(v);
        while (kept.empty() && static_cast<int>(pool.size()) >= N) {
          std::vector<int> pick;
          const int K = static_cast<int>(pool.size());
          for (int i = 0; i < N; ++i)
            pick.push_back(pool[N == 1 ? 0
                                       : static_cast<int>(std::llround(
                                             double(i) * (K - 1) / (N - 1)))]);
          bool all = true;
          for (int v : pick) {
            auto it = exact.find(v);
            if (it == exact.end()) {
              const auto vis =
                  Measure(ctx, scene.layout, {}, scene.instances, targets, cams[v]);
              const TargetCheck tc = CheckTargets(vc, targets, vis);
              lo = std::min(lo, tc.lo);
              hi = std::max(hi, tc.hi);
              it = exact.emplace(v, tc.ok).first;
            }
            all = all && it->second;
          }
          if (all) kept = pick;
          std::vector<int> rest;
          for (int v : pool)
            if (!exact.count(v) || exact[v]) rest.push_back(v);
          pool = rest;
        }
        if (!kept.empty()) break;
      }
      int passing = 0;
      for (int v : near) passing += !exact.count(v) || exact[v];
      if (kept.empty() && passing > best_kept) {
        best_kept = passing;
        best_lo = lo;
        best_hi = hi;
      }
      if (kept.empty()) continue;
    }
    // A static scene keeps one light and background along its sequence.
    Rng light_rng(DeriveSeed(c.seed, scene_id, 0, Purpose::kLight));
    const Light light = DrawLight(c.light, &light_rng);
    Rng bg_rng(DeriveSeed(c.seed, scene_id, 0, Purpose::kBackground));
    const Background bg = DrawBackground(c.background, ctx.file, &bg_rng);
    for (int v : kept) {
      PlannedView view;
      view.camera = cams[v];
      view.light = light;
      view.background = bg;
      view.candidate = v;
      scene.views.push_back(view);
    }
    return scene;
  }
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "scene %d: after %d layouts, at most about %d of %d candidate views had every "
                "target's visibility in %s (%d needed); target visibility reached %.3f to %.3f",
                scene_id, attempts, best_kept, candidates, RangeText(vc).c_str(),
                c.camera.views, best_lo, best_hi);
  throw BadInput(ctx.file, "visibility.range", buf);
}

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
    Rng rng(DeriveSeed(c.seed, s, 0, Purpose::kMaterial, i));
    scene->appearance.push_back(draw(L.models[L.objects[i].model], L.objects[i].role, &rng));
  }
  if (!c.plane_appearance.IsDefault()) {
    Rng rng(DeriveSeed(c.seed, s, 0, Purpose::kMaterial, 1ull << 32));
    scene->plane_appearance = DrawAppearance(c.plane_appearance, kPlaneTextureSizeMm, &rng);
  }
  for (PlannedView& view : scene->views) {
    for (size_t k = 0; k < view.extra.size(); ++k) {
      Rng rng(DeriveSeed(c.seed, s, view.candidate, Purpose::kMaterial, (2ull << 32) + k));
      view.extra_appearance.push_back(draw(L.models[view.extra[k].model], Role::kOccluder, &rng));
    }
  }
}

}  // namespace

PlannedScene PlanScene(const PlanContext& ctx, int scene_id) {
  PlannedScene scene = ctx.config->visibility.mode == VisibilityMode::kPerView
                           ? PlanPerView(ctx, scene_id)
                           : PlanStatic(ctx, scene_id);
  DrawAppearances(ctx, &scene);
  return scene;
}

}  // namespace occ
