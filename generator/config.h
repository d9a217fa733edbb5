// Generator configs: what `occbench generate --config FILE` reads and what a
// preset is (a preset is a config embedded in the binary). Every field has a
// default; an unknown key, a wrong type or an out-of-range value is bad input
// naming the file and the field. The resolved config (every default filled
// in) is written back as dataset.json, and reading that file again gives the
// same config.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "renderer/renderer.h"
#include "scenes/layout.h"
#include "scenes/model_library.h"
#include "scenes/trajectory.h"
#include "util/error.h"

namespace occ {

// Per-instance randomisation of a model's colours (the renderer's
// Appearance; domain randomisation for training data): each instance draws
// a blend weight in color_mix towards a random colour (each channel uniform
// in [0.05, 0.95]) and a strength in texture for a procedural pattern in its
// own coordinates (period 8 to 40 % of the group's size_mm). Both [0, 0]
// (the default) keep the model's colours and draw nothing, so configs
// without it give the bytes they gave before it existed.
struct AppearanceConfig {
  std::pair<double, double> color_mix = {0, 0};  // in [0, 1]
  std::pair<double, double> texture = {0, 0};    // in [0, 1]
  bool IsDefault() const { return color_mix.second == 0 && texture.second == 0; }
};

struct ObjectGroup {
  // One model, or a pool: each instance draws one of them (per scene).
  std::vector<std::string> models;
  double size_mm = 100;
  std::pair<int, int> count = {1, 1};  // drawn per scene, inclusive
  Role role = Role::kTarget;
  bool vary_shape = true;       // procedural models: a shape variant per instance
  std::string up;               // ModelSpec::up for files
  AppearanceConfig appearance;  // drawn per instance
};

enum class VisibilityMode { kNone, kSequence, kPerView };

struct VisibilityConfig {
  VisibilityMode mode = VisibilityMode::kNone;
  double min = 0, max = 1;    // range for every target in a kept view
  int candidates_factor = 4;  // sequence: candidate views per kept view
  int max_layouts = 12;       // sequence: layout redraws before giving up
  int max_tries = 40;         // per-view: occluder redraws per image
  double min_visible_px = 0;  // a target must show this many pixels
  // per-view: when max_tries draws from a view's camera all miss, the camera
  // is drawn afresh (anywhere on the trajectory's cap) up to this many times,
  // max_tries draws each, before the aimed fallback. For several targets
  // that hide one another below the range from some cameras (occluders can
  // only lower visibility). 0: never.
  int camera_redraws = 0;
};

struct CameraConfig {
  std::string trajectory = "orbit";  // orbit | hemisphere
  int views = 20;
  std::pair<double, double> radius_mm = {600, 600};          // per scene
  std::pair<double, double> elevation_deg = {25, 25};        // orbit: per scene
  std::pair<double, double> elevation_range_deg = {10, 60};  // hemisphere
  double arc_deg = 360;
  CameraJitter jitter;
  double look_at_offset_mm = 0;  // per scene, random offset of the target
};

struct LightConfig {
  std::pair<double, double> elevation_deg = {35, 80};
  std::pair<double, double> intensity = {0.75, 1.0};
  std::pair<double, double> ambient = {0.3, 0.3};  // drawn per light
  double color_jitter = 0.08;
};

struct BackgroundConfig {
  Background::Kind kind = Background::Kind::kPattern;
  Eigen::Vector3f color = Eigen::Vector3f(0.45f, 0.5f, 0.55f);
  std::string folder;  // kImage: images drawn from this folder
  // The drawn base colour is `color` plus a grey shift in
  // [-color_jitter, color_jitter]; with random_color both pattern colours
  // are drawn instead, each channel uniform in [0.05, 0.95].
  double color_jitter = 0.08;
  bool random_color = false;
};

// The longest split name a config may give: it names a folder and the COCO
// export coco/instances_SPLIT.json (README, Input limits).
inline constexpr size_t kMaxSplitNameBytes = 100;

struct GeneratorConfig {
  std::string name = "custom";
  std::string split = "test";  // letters, digits, '_', '-'; 1 to 100 bytes
  uint64_t seed = 0;
  int scenes = 1;
  int width = 640, height = 480;
  double hfov_deg = 60;
  int rgb_samples = 2;
  std::vector<ObjectGroup> objects;
  LayoutParams layout;
  CameraConfig camera;
  VisibilityConfig visibility;
  LightConfig light;
  BackgroundConfig background;
  double leaf_size_mm = 60;           // canopy leaves
  AppearanceConfig plane_appearance;  // table and pile: the ground plane
  AppearanceConfig leaf_appearance;   // canopy: each leaf
};

// Parses and validates; `file` names the source in errors.
GeneratorConfig ParseGeneratorConfig(const nlohmann::json& j, const std::string& file);
// A file holding {"preset": NAME, ...} starts from that preset and merges
// the rest into it (JSON merge patch): {"preset": "duck", "scenes": 2}.
GeneratorConfig LoadGeneratorConfig(const std::string& path);
// The same for a config already read (`path` names it in errors).
GeneratorConfig ResolveGeneratorConfig(nlohmann::json j, const std::string& path);

// The resolved config as JSON (every field, defaults filled in).
nlohmann::ordered_json ToJson(const GeneratorConfig& c);

// A command-line option that changes a config (generate --seed, --visibility):
// a JSON merge patch (RFC 7386) of the fields it sets.
struct ConfigOverride {
  std::string option;               // "--visibility"
  std::string value;                // as given: "0.3:0.6"
  std::vector<std::string> fields;  // what it sets: "visibility.range", ...
  nlohmann::json patch;             // {"visibility": {"range": [0.3, 0.6]}}
};

// Where a config's fields came from, for errors: the config file (or
// "preset:NAME") and the options that set fields after it.
class ConfigOrigin {
 public:
  explicit ConfigOrigin(std::string file = "config") : file_(std::move(file)) {}
  const std::string& file() const { return file_; }
  // `o` set its fields (and whatever lies under them: "visibility.range"
  // covers "visibility.range[0]").
  void SetBy(const ConfigOverride& o);
  // The option that set `field` (the last one), or null.
  const ConfigOverride* SetterOf(const std::string& field) const;
  // Bad input about `field`: naming the option that set it, its value and
  // the field (file "", field "--visibility", "'0.95:1' (visibility.range):
  // MESSAGE"), else the file and the field.
  Error Bad(const std::string& field, const std::string& message) const;

 private:
  std::string file_;
  std::vector<ConfigOverride> setters_;
};

// --seed S: {"seed": S}.
ConfigOverride SeedOverride(uint64_t seed);
// --visibility MIN:MAX: visibility.range (and, for a config whose mode is
// none, visibility.mode "sequence"). Text that is not two numbers around a
// colon is bad input naming --visibility; the range itself is checked by
// ApplyOverrides, as the config's own field is.
ConfigOverride VisibilityOverride(const std::string& text, const GeneratorConfig& config);

// The config with each override's patch merged into its JSON (ToJson) and
// parsed again: an option's value is validated as the field it sets, and
// an error in it names the option (ConfigOrigin::Bad). Records each override
// in *origin, so that later errors about its fields (a range that cannot be
// met) name it too. No overrides: the config unchanged.
GeneratorConfig ApplyOverrides(const GeneratorConfig& config,
                               const std::vector<ConfigOverride>& overrides, ConfigOrigin* origin);

// Presets: tiny, duck, cups, fruit, duck-train, cups-train, fruit-train.
std::vector<std::string> PresetNames();
GeneratorConfig LoadPreset(const std::string& name);

}  // namespace occ
