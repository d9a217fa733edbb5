#include "generator/config.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "dataset/json_util.h"
#include "dataset/strict_json.h"
#include "generator/presets.h"
#include "util/error.h"

namespace occ {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180;

std::pair<int, int> IntRange(JsonReader& r, const std::string& key, std::pair<int, int> fallback,
                             int min, int max) {
  if (!r.Has(key)) return fallback;
  const nlohmann::json& v = r.json().at(key);
  // Compared as 64-bit values before narrowing: get<int>() of 2^32 + 1 is 1.
  auto in_range = [&](const nlohmann::json& x) {
    if (x.is_number_unsigned()) return x.get<uint64_t>() <= static_cast<uint64_t>(max);
    const int64_t n = x.get<int64_t>();
    return n >= min && n <= max;
  };
  const bool one = v.is_number_integer();
  const bool two =
      v.is_array() && v.size() == 2 && v[0].is_number_integer() && v[1].is_number_integer();
  if (!one && !two) {
    throw r.Bad(key, "expected an integer or [min, max] integers, got " + ShortValue(v.dump()));
  }
  const std::string within = "within [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (one ? !in_range(v) : !in_range(v[0]) || !in_range(v[1])) {
    throw r.Bad(key, "expected integers " + within + ", got " + ShortValue(v.dump()));
  }
  const std::pair<int, int> out = one ? std::make_pair(v.get<int>(), v.get<int>())
                                      : std::make_pair(v[0].get<int>(), v[1].get<int>());
  if (out.first > out.second) throw r.Bad(key, "expected min <= max " + within);
  return out;
}

std::pair<double, double> CheckedRange(JsonReader& r, const std::string& key,
                                       std::pair<double, double> fallback, double min, double max) {
  const auto v = r.Range(key, fallback);
  if (v.first < min || v.second > max) {
    throw r.Bad(
        key, "expected values within [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return v;
}

std::string Short(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", x);
  return buf;
}

// A number within [lo, hi] (unit for the message), checked before any use:
// an absurd value is reported as the field it is, not as what it breaks.
double NumberIn(JsonReader& r, const std::string& key, double fallback, double lo, double hi,
                const std::string& unit) {
  const double v = r.Number(key, fallback);
  if (!(v >= lo && v <= hi)) {
    throw r.Bad(key, "expected a number within [" + Short(lo) + ", " + Short(hi) + "]" +
                         (unit.empty() ? "" : " " + unit) + ", got " + Short(v));
  }
  return v;
}

// Lengths in mm: 1 um to 1 km; angles in degrees.
constexpr double kMinMm = 1e-3, kMaxMm = 1e6;

Eigen::Vector3f Color(JsonReader& r, const std::string& key, const Eigen::Vector3f& fallback) {
  const auto v = r.OptionalNumbers(key, 3);
  if (!v) return fallback;
  for (double x : *v)
    if (x < 0 || x > 1) throw r.Bad(key, "expected [r, g, b] in [0, 1]");
  return Eigen::Vector3f((*v)[0], (*v)[1], (*v)[2]);
}

AppearanceConfig ParseAppearance(JsonReader& r, const std::string& key) {
  AppearanceConfig a;
  auto o = r.OptionalObject(key);
  if (!o) return a;
  a.color_mix = CheckedRange(*o, "color_mix", a.color_mix, 0, 1);
  a.texture = CheckedRange(*o, "texture", a.texture, 0, 1);
  o->CheckNoUnknownKeys();
  return a;
}

ObjectGroup ParseGroup(JsonReader& r) {
  ObjectGroup g;
  const nlohmann::json* m = r.Has("model") ? &r.json().at("model") : nullptr;
  if (m == nullptr) throw r.Bad("model", "missing (required field)");
  if (m->is_string()) {
    g.models = {m->get<std::string>()};
  } else if (m->is_array() && !m->empty()) {
    for (const auto& x : *m) {
      if (!x.is_string()) throw r.Bad("model", "expected strings");
      g.models.push_back(x.get<std::string>());
    }
  } else {
    throw r.Bad("model", "expected a model name or path, or a list of them");
  }
  for (const std::string& s : g.models)
    if (s.empty()) throw r.Bad("model", "expected a non-empty name or path");
  g.size_mm = r.Positive("size_mm", g.size_mm);
  NumberIn(r, "size_mm", g.size_mm, kMinMm, kMaxMm, "mm");
  g.count = IntRange(r, "count", g.count, 0, 1000);
  const std::string role = r.Choice("role", "target", {"target", "distractor"});
  g.role = role == "target" ? Role::kTarget : Role::kDistractor;
  g.vary_shape = r.Bool("vary_shape", g.vary_shape);
  g.up = r.Choice("up", "", {"", "+x", "-x", "+y", "-y", "+z", "-z"});
  g.appearance = ParseAppearance(r, "appearance");
  r.CheckNoUnknownKeys();
  return g;
}

void ParseLayout(JsonReader& r, GeneratorConfig* c) {
  LayoutParams& L = c->layout;
  L.field = r.path();
  const std::string kind = r.Choice("kind", "table", {"table", "pile", "canopy"});
  L.kind = kind == "table"  ? LayoutKind::kTable
           : kind == "pile" ? LayoutKind::kPile
                            : LayoutKind::kCanopy;
  if (L.kind == LayoutKind::kTable) {
    L.table.radius_mm = NumberIn(r, "radius_mm", L.table.radius_mm, kMinMm, kMaxMm, "mm");
    L.table.gap_mm = NumberIn(r, "gap_mm", L.table.gap_mm, 0, kMaxMm, "mm");
    L.table.compact = r.Bool("compact", L.table.compact);
  } else if (L.kind == LayoutKind::kPile) {
    L.pile.radius_mm = NumberIn(r, "radius_mm", L.pile.radius_mm, kMinMm, kMaxMm, "mm");
  } else {
    const auto h = r.OptionalNumbers("half_extent_mm", 3);
    if (h) {
      for (double x : *h)
        if (!(x >= kMinMm && x <= kMaxMm))
          throw r.Bad("half_extent_mm", "expected sizes within [0.001, 1e+06] mm, got " + Short(x));
      L.canopy.half_extent_mm = Eigen::Vector3d((*h)[0], (*h)[1], (*h)[2]);
    }
    L.canopy.max_tilt_rad =
        NumberIn(r, "max_tilt_deg", L.canopy.max_tilt_rad / kDeg, 0, 180, "degrees") * kDeg;
    L.canopy.leaves = static_cast<int>(r.Integer("leaves", L.canopy.leaves, 0, 2000));
    c->leaf_size_mm = NumberIn(r, "leaf_size_mm", c->leaf_size_mm, kMinMm, kMaxMm, "mm");
    c->leaf_appearance = ParseAppearance(r, "leaf_appearance");
  }
  if (L.kind != LayoutKind::kCanopy) {
    L.ground_plane = r.Bool("ground_plane", L.ground_plane);
    L.plane_color = Color(r, "plane_color", L.plane_color);
    c->plane_appearance = ParseAppearance(r, "plane_appearance");
  }
  L.targets_first = r.Bool("targets_first", L.targets_first);
  L.margin = NumberIn(r, "margin", L.margin, 0, 10, "(a fraction of the MVEE)");
  L.max_attempts = static_cast<int>(r.Integer("max_attempts", L.max_attempts, 1, 100000));
  L.max_restarts = static_cast<int>(r.Integer("max_restarts", L.max_restarts, 0, 1000));
  r.CheckNoUnknownKeys();
}

void ParseCamera(JsonReader& r, CameraConfig* c) {
  c->trajectory = r.Choice("trajectory", c->trajectory, {"orbit", "hemisphere"});
  c->views = static_cast<int>(r.Integer("views", c->views, 1, 100000));
  c->radius_mm = CheckedRange(r, "radius_mm", c->radius_mm, 1e-3, 1e7);
  if (c->trajectory == "orbit") {
    c->elevation_deg = CheckedRange(r, "elevation_deg", c->elevation_deg, -89.9, 89.9);
    c->arc_deg = r.Number("arc_deg", c->arc_deg);
    if (!(c->arc_deg > 0) || c->arc_deg > 360) throw r.Bad("arc_deg", "expected (0, 360]");
  } else {
    c->elevation_range_deg =
        CheckedRange(r, "elevation_range_deg", c->elevation_range_deg, -89.9, 89.9);
  }
  c->look_at_offset_mm = NumberIn(r, "look_at_offset_mm", c->look_at_offset_mm, 0, kMaxMm, "mm");
  if (auto j = r.OptionalObject("jitter")) {
    CameraJitter& J = c->jitter;
    // Standard deviations.
    J.position_mm = NumberIn(*j, "position_mm", J.position_mm, 0, kMaxMm, "mm");
    J.elevation_rad =
        NumberIn(*j, "elevation_deg", J.elevation_rad / kDeg, 0, 90, "degrees") * kDeg;
    J.radius_mm = NumberIn(*j, "radius_mm", J.radius_mm, 0, kMaxMm, "mm");
    J.look_at_mm = NumberIn(*j, "look_at_mm", J.look_at_mm, 0, kMaxMm, "mm");
    J.roll_rad = NumberIn(*j, "roll_deg", J.roll_rad / kDeg, 0, 180, "degrees") * kDeg;
    j->CheckNoUnknownKeys();
  }
  r.CheckNoUnknownKeys();
}

void ParseVisibility(JsonReader& r, VisibilityConfig* v) {
  const std::string mode = r.Choice("mode", "none", {"none", "sequence", "per-view"});
  v->mode = mode == "none"       ? VisibilityMode::kNone
            : mode == "sequence" ? VisibilityMode::kSequence
                                 : VisibilityMode::kPerView;
  const auto range = CheckedRange(r, "range", {v->min, v->max}, 0, 1);
  v->min = range.first;
  v->max = range.second;
  v->candidates_factor =
      static_cast<int>(r.Integer("candidates_factor", v->candidates_factor, 1, 1000));
  v->max_layouts = static_cast<int>(r.Integer("max_layouts", v->max_layouts, 1, 10000));
  v->max_tries = static_cast<int>(r.Integer("max_tries", v->max_tries, 1, 100000));
  v->min_visible_px =
      NumberIn(r, "min_visible_px", v->min_visible_px, 0, 16384.0 * 16384.0, "pixels");
  v->camera_redraws = static_cast<int>(r.Integer("camera_redraws", v->camera_redraws, 0, 100000));
  r.CheckNoUnknownKeys();
}

}  // namespace

GeneratorConfig ParseGeneratorConfig(const nlohmann::json& j, const std::string& file) {
  GeneratorConfig c;
  JsonReader r(j, file);
  c.name = r.String("name", c.name);
  c.split = r.String("split", c.split);
  // A folder name, and part of coco/instances_SPLIT.json (NAME_MAX 255).
  if (c.split.size() > kMaxSplitNameBytes) {
    throw r.Bad("split", "expected at most " + std::to_string(kMaxSplitNameBytes) +
                             " bytes, got \"" + ShortValue(c.split) + "\"");
  }
  for (char ch : c.split)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-'))
      throw r.Bad("split", "expected letters, digits, '_' or '-'");
  if (c.split.empty()) throw r.Bad("split", "expected a non-empty name");
  if (r.Has("seed")) {
    const nlohmann::json& s = j.at("seed");
    if (!s.is_number_unsigned() && !(s.is_number_integer() && s.get<int64_t>() >= 0))
      throw r.Bad("seed", "expected a non-negative 64-bit integer");
    c.seed = s.get<uint64_t>();
  }
  c.scenes = static_cast<int>(r.Integer("scenes", c.scenes, 1, 1000000));
  if (auto im = r.OptionalObject("image")) {
    c.width = static_cast<int>(im->Integer("width", c.width, 8, 16384));
    c.height = static_cast<int>(im->Integer("height", c.height, 8, 16384));
    c.hfov_deg = im->Number("hfov_deg", c.hfov_deg);
    if (!(c.hfov_deg > 0 && c.hfov_deg < 179)) throw im->Bad("hfov_deg", "expected (0, 179)");
    c.rgb_samples = static_cast<int>(im->Integer("rgb_samples", c.rgb_samples, 1, 8));
    im->CheckNoUnknownKeys();
  }
  for (JsonReader& g : r.Array("objects")) c.objects.push_back(ParseGroup(g));
  if (c.objects.empty()) throw r.Bad("objects", "expected at least one object group");
  bool any_target = false;
  for (const ObjectGroup& g : c.objects)
    any_target |= g.role == Role::kTarget && g.count.second > 0;
  if (!any_target) throw r.Bad("objects", "expected at least one target");
  if (auto l = r.OptionalObject("layout"))
    ParseLayout(*l, &c);
  else
    c.layout.field = "layout";
  if (auto cam = r.OptionalObject("camera")) ParseCamera(*cam, &c.camera);
  if (auto v = r.OptionalObject("visibility")) ParseVisibility(*v, &c.visibility);
  if (auto l = r.OptionalObject("light")) {
    c.light.elevation_deg = CheckedRange(*l, "elevation_deg", c.light.elevation_deg, -90, 90);
    c.light.intensity = CheckedRange(*l, "intensity", c.light.intensity, 0, 10);
    c.light.ambient = l->Range("ambient", c.light.ambient);
    c.light.color_jitter = l->Number("color_jitter", c.light.color_jitter);
    if (c.light.ambient.first < 0 || c.light.ambient.second > 1)
      throw l->Bad("ambient", "expected a number or [min, max] within [0, 1]");
    if (c.light.color_jitter < 0 || c.light.color_jitter > 1)
      throw l->Bad("color_jitter", "expected [0, 1]");
    l->CheckNoUnknownKeys();
  }
  if (auto b = r.OptionalObject("background")) {
    const std::string kind = b->Choice("kind", "pattern", {"solid", "pattern", "images"});
    c.background.kind = kind == "solid"     ? Background::Kind::kSolid
                        : kind == "pattern" ? Background::Kind::kPattern
                                            : Background::Kind::kImage;
    c.background.color = Color(*b, "color", c.background.color);
    c.background.folder = b->String("folder", "");
    c.background.color_jitter = b->Number("color_jitter", c.background.color_jitter);
    if (c.background.color_jitter < 0 || c.background.color_jitter > 1)
      throw b->Bad("color_jitter", "expected [0, 1]");
    c.background.random_color = b->Bool("random_color", c.background.random_color);
    if (c.background.kind == Background::Kind::kImage && c.background.folder.empty())
      throw b->Bad("folder", "expected a folder of images for kind \"images\"");
    b->CheckNoUnknownKeys();
  }
  r.CheckNoUnknownKeys();
  return c;
}

GeneratorConfig LoadGeneratorConfig(const std::string& path) {
  return ResolveGeneratorConfig(LoadJsonFile(path, kConfigFileLimit), path);
}

GeneratorConfig ResolveGeneratorConfig(nlohmann::json j, const std::string& path) {
  if (j.is_object() && j.contains("preset")) {
    // {"preset": NAME, ...}: the preset with the rest merged into it as a
    // JSON merge patch (RFC 7386: objects merge, anything else replaces,
    // null deletes).
    const nlohmann::json& name = j.at("preset");
    const PresetText* base = nullptr;
    for (const PresetText& p : Presets())
      if (name.is_string() && p.name == name.get<std::string>()) base = &p;
    if (!base) {
      std::string names;
      for (const PresetText& p : Presets()) names += (names.empty() ? "" : ", ") + p.name;
      throw BadInput(path, "preset", "expected one of: " + names);
    }
    nlohmann::json merged = ParseJson(base->json, "preset:" + base->name);
    j.erase("preset");
    merged.merge_patch(j);
    return ParseGeneratorConfig(merged, path);
  }
  return ParseGeneratorConfig(j, path);
}

namespace {

nlohmann::ordered_json Pair(const std::pair<double, double>& p) {
  return nlohmann::ordered_json::array({p.first, p.second});
}
nlohmann::ordered_json Rgb(const Eigen::Vector3f& c) {
  return nlohmann::ordered_json::array({c.x(), c.y(), c.z()});
}
nlohmann::ordered_json AppearanceJson(const AppearanceConfig& a) {
  return {{"color_mix", Pair(a.color_mix)}, {"texture", Pair(a.texture)}};
}

}  // namespace

nlohmann::ordered_json ToJson(const GeneratorConfig& c) {
  nlohmann::ordered_json j;
  j["name"] = c.name;
  j["split"] = c.split;
  j["seed"] = c.seed;
  j["scenes"] = c.scenes;
  j["image"] = {{"width", c.width},
                {"height", c.height},
                {"hfov_deg", c.hfov_deg},
                {"rgb_samples", c.rgb_samples}};
  auto& objs = j["objects"] = nlohmann::ordered_json::array();
  for (const ObjectGroup& g : c.objects) {
    nlohmann::ordered_json o;
    o["model"] = g.models.size() == 1 ? nlohmann::ordered_json(g.models[0])
                                      : nlohmann::ordered_json(g.models);
    o["size_mm"] = g.size_mm;
    o["count"] = {g.count.first, g.count.second};
    o["role"] = g.role == Role::kTarget ? "target" : "distractor";
    o["vary_shape"] = g.vary_shape;
    o["up"] = g.up;
    // Options added after datasets were published are written only when
    // set, so that dataset.json of every config without them keeps its bytes.
    if (!g.appearance.IsDefault()) o["appearance"] = AppearanceJson(g.appearance);
    objs.push_back(o);
  }
  const LayoutParams& L = c.layout;
  nlohmann::ordered_json l;
  if (L.kind == LayoutKind::kTable) {
    l = {{"kind", "table"},
         {"radius_mm", L.table.radius_mm},
         {"gap_mm", L.table.gap_mm},
         {"compact", L.table.compact}};
  } else if (L.kind == LayoutKind::kPile) {
    l = {{"kind", "pile"}, {"radius_mm", L.pile.radius_mm}};
  } else {
    const Eigen::Vector3d& h = L.canopy.half_extent_mm;
    l = {{"kind", "canopy"},
         {"half_extent_mm", {h.x(), h.y(), h.z()}},
         {"max_tilt_deg", L.canopy.max_tilt_rad / kDeg},
         {"leaves", L.canopy.leaves},
         {"leaf_size_mm", c.leaf_size_mm}};
    if (!c.leaf_appearance.IsDefault()) l["leaf_appearance"] = AppearanceJson(c.leaf_appearance);
  }
  if (L.kind != LayoutKind::kCanopy) {
    l["ground_plane"] = L.ground_plane;
    l["plane_color"] = Rgb(L.plane_color);
    if (!c.plane_appearance.IsDefault()) l["plane_appearance"] = AppearanceJson(c.plane_appearance);
  }
  l["targets_first"] = L.targets_first;
  l["margin"] = L.margin;
  l["max_attempts"] = L.max_attempts;
  l["max_restarts"] = L.max_restarts;
  j["layout"] = l;
  const CameraConfig& C = c.camera;
  nlohmann::ordered_json cam = {
      {"trajectory", C.trajectory}, {"views", C.views}, {"radius_mm", Pair(C.radius_mm)}};
  if (C.trajectory == "orbit") {
    cam["elevation_deg"] = Pair(C.elevation_deg);
    cam["arc_deg"] = C.arc_deg;
  } else {
    cam["elevation_range_deg"] = Pair(C.elevation_range_deg);
  }
  cam["look_at_offset_mm"] = C.look_at_offset_mm;
  cam["jitter"] = {{"position_mm", C.jitter.position_mm},
                   {"elevation_deg", C.jitter.elevation_rad / kDeg},
                   {"radius_mm", C.jitter.radius_mm},
                   {"look_at_mm", C.jitter.look_at_mm},
                   {"roll_deg", C.jitter.roll_rad / kDeg}};
  j["camera"] = cam;
  const VisibilityConfig& V = c.visibility;
  j["visibility"] = {{"mode", V.mode == VisibilityMode::kNone       ? "none"
                              : V.mode == VisibilityMode::kSequence ? "sequence"
                                                                    : "per-view"},
                     {"range", {V.min, V.max}},
                     {"candidates_factor", V.candidates_factor},
                     {"max_layouts", V.max_layouts},
                     {"max_tries", V.max_tries},
                     {"min_visible_px", V.min_visible_px}};
  if (V.camera_redraws != 0) j["visibility"]["camera_redraws"] = V.camera_redraws;
  j["light"] = {{"elevation_deg", Pair(c.light.elevation_deg)},
                {"intensity", Pair(c.light.intensity)},
                {"ambient", c.light.ambient.first == c.light.ambient.second
                                ? nlohmann::ordered_json(c.light.ambient.first)
                                : Pair(c.light.ambient)},
                {"color_jitter", c.light.color_jitter}};
  const BackgroundConfig& B = c.background;
  j["background"] = {{"kind", B.kind == Background::Kind::kSolid     ? "solid"
                              : B.kind == Background::Kind::kPattern ? "pattern"
                                                                     : "images"},
                     {"color", Rgb(B.color)},
                     {"folder", B.folder}};
  if (B.color_jitter != 0.08) j["background"]["color_jitter"] = B.color_jitter;
  if (B.random_color) j["background"]["random_color"] = true;
  return j;
}

}  // namespace occ

namespace occ {

namespace {

// `field` is `under` or lies under it ("visibility.range[0]" under
// "visibility.range").
bool LiesUnder(const std::string& field, const std::string& under) {
  if (field.compare(0, under.size(), under) != 0) return false;
  return field.size() == under.size() || field[under.size()] == '.' || field[under.size()] == '[';
}

Error OptionError(const ConfigOverride& o, const std::string& field, const std::string& message) {
  return BadInput(
      "", o.option,
      "'" + ShortValue(o.value) + "'" + (field.empty() ? "" : " (" + field + ")") + ": " + message);
}

}  // namespace

void ConfigOrigin::SetBy(const ConfigOverride& o) { setters_.push_back(o); }

const ConfigOverride* ConfigOrigin::SetterOf(const std::string& field) const {
  for (auto it = setters_.rbegin(); it != setters_.rend(); ++it)
    for (const std::string& f : it->fields)
      if (LiesUnder(field, f)) return &*it;
  return nullptr;
}

Error ConfigOrigin::Bad(const std::string& field, const std::string& message) const {
  if (const ConfigOverride* o = SetterOf(field)) return OptionError(*o, field, message);
  return BadInput(file_, field, message);
}

ConfigOverride SeedOverride(uint64_t seed) {
  ConfigOverride o;
  o.option = "--seed";
  o.value = std::to_string(seed);
  o.fields = {"seed"};
  o.patch = {{"seed", seed}};
  return o;
}

ConfigOverride VisibilityOverride(const std::string& text, const GeneratorConfig& config) {
  ConfigOverride o;
  o.option = "--visibility";
  o.value = text;
  const size_t colon = text.find(':');
  double lo = 0, hi = 0;
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    size_t used = 0;
    lo = std::stod(text.substr(0, colon), &used);
    if (used != colon) throw std::invalid_argument("trailing");
    const std::string rest = text.substr(colon + 1);
    hi = std::stod(rest, &used);
    if (used != rest.size()) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw BadInput("", o.option, "expected MIN:MAX, got '" + ShortValue(text) + "'");
  }
  o.fields = {"visibility.range"};
  o.patch = {{"visibility", {{"range", {lo, hi}}}}};
  if (config.visibility.mode == VisibilityMode::kNone) {
    o.fields.push_back("visibility.mode");
    o.patch["visibility"]["mode"] = "sequence";
  }
  return o;
}

GeneratorConfig ApplyOverrides(const GeneratorConfig& config,
                               const std::vector<ConfigOverride>& overrides, ConfigOrigin* origin) {
  if (overrides.empty()) return config;
  nlohmann::json j = nlohmann::json::parse(ToJson(config).dump());
  GeneratorConfig out = config;
  for (const ConfigOverride& o : overrides) {
    j.merge_patch(o.patch);
    origin->SetBy(o);
    try {
      out = ParseGeneratorConfig(j, origin->file());
    } catch (const Error& e) {
      if (e.kind() != Error::Kind::kBadInput) throw;
      // The config was valid before the option: the option is at fault.
      const ConfigOverride* by = origin->SetterOf(e.field());
      throw OptionError(by ? *by : o, e.field(), e.message());
    }
  }
  return out;
}

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const PresetText& p : Presets()) names.push_back(p.name);
  return names;
}

GeneratorConfig LoadPreset(const std::string& name) {
  for (const PresetText& p : Presets()) {
    if (p.name == name) {
      return ParseGeneratorConfig(ParseJson(p.json, "preset:" + name), "preset:" + name);
    }
  }
  std::string names;
  for (const PresetText& p : Presets()) names += (names.empty() ? "" : ", ") + p.name;
  throw BadInput("", "--preset", "unknown preset '" + name + "' (expected one of: " + names + ")");
}

}  // namespace occ
