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
#include <vector>

#include "renderer/renderer.h"
#include "scenes/layout.h"
#include "scenes/model_library.h"
#include "scenes/trajectory.h"

namespace occ {

struct ObjectGroup {
  // One model, or a pool: each instance draws one of them (per scene).
  std::vector<std::string> models;
  double size_mm = 100;
  std::pair<int, int> count = {1, 1};  // drawn per scene, inclusive
  Role role = Role::kTarget;
  bool vary_shape = true;  // procedural models: a shape variant per instance
  std::string up;          // ModelSpec::up for files
};

enum class VisibilityMode { kNone, kSequence, kPerView };

struct VisibilityConfig {
  VisibilityMode mode = VisibilityMode::kNone;
  double min = 0, max = 1;   // range for every target in a kept view
  int candidates_factor = 4; // sequence: candidate views per kept view
  int max_layouts = 12;      // sequence: layout redraws before giving up
  int max_tries = 40;        // per-view: occluder redraws per image
  double min_visible_px = 0; // a target must show this many pixels
};

struct CameraConfig {
  std::string trajectory = "orbit";  // orbit | hemisphere
  int views = 20;
  std::pair<double, double> radius_mm = {600, 600};  // per scene
  std::pair<double, double> elevation_deg = {25, 25};  // orbit: per scene
  std::pair<double, double> elevation_range_deg = {10, 60};  // hemisphere
  double arc_deg = 360;
  CameraJitter jitter;
  double look_at_offset_mm = 0;  // per scene, random offset of the target
};

struct LightConfig {
  std::pair<double, double> elevation_deg = {35, 80};
  std::pair<double, double> intensity = {0.75, 1.0};
  double ambient = 0.3;
  double color_jitter = 0.08;
};

struct BackgroundConfig {
  Background::Kind kind = Background::Kind::kPattern;
  Eigen::Vector3f color = Eigen::Vector3f(0.45f, 0.5f, 0.55f);
  std::string folder;  // kImage: images drawn from this folder
};

struct GeneratorConfig {
  std::string name = "custom";
  std::string split = "test";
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
  double leaf_size_mm = 60;  // canopy leaves
};

// Parses and validates; `file` names the source in errors.
GeneratorConfig ParseGeneratorConfig(const nlohmann::json& j,
                                     const std::string& file);
// A file holding {"preset": NAME, ...} starts from that preset and merges
// the rest into it (JSON merge patch): {"preset": "duck", "scenes": 2}.
GeneratorConfig LoadGeneratorConfig(const std::string& path);

// The resolved config as JSON (every field, defaults filled in).
nlohmann::ordered_json ToJson(const GeneratorConfig& c);

// Presets: tiny, duck, cups, fruit, duck-train.
std::vector<std::string> PresetNames();
GeneratorConfig LoadPreset(const std::string& name);

}  // namespace occ
