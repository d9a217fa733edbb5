// 3D scoring of estimates (SPEC section 6, paper Tables I and II).
//
// Per instance of every scene: O3D = 100 x volume IoU of the GT and the
// estimated ellipsoid, the axis-angle error (degrees) between their major
// axes with the sign ignored, and the position error (mm) between their
// centres. An instance is estimable when at least 3 of the views the
// estimation was allowed to use (the file's "views" for its scene, else all
// of the scene's images) show it with a GT ellipse and visib_fract >= 0.1.
// Averages run over the estimable instances: one without an estimate scores
// O3D 0 and counts as failed; angle and position errors, which have no value
// for a missing estimate, average over the estimable instances estimated.
// Estimates of instances that are not estimable are scored (listed) but
// enter no average.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dataset/estimates_file.h"
#include "dataset/scene_io.h"

namespace occ {

inline constexpr int kMinEstimableViews = 3;
inline constexpr double kMinEstimableVisibility = 0.1;

struct InstanceScore3d {
  int scene_id = 0;
  int inst_id = 0;
  int obj_id = 0;
  int usable_views = 0;  // allowed views with a GT ellipse, visib >= 0.1
  bool estimable = false;
  bool estimated = false;
  double O3D = 0;          // percent
  double angle_deg = 0;    // when estimated
  double position_mm = 0;  // when estimated
  std::string reason;      // the method's reason when it failed
};

struct Score3d {
  int instances = 0;  // all instances of the scenes
  int estimable = 0;
  int estimated = 0;  // estimable and estimated
  int failed = 0;     // estimable, no estimate
  double O3D = 0;     // mean over estimable (percent)
  double angle_deg = 0;
  double position_mm = 0;
  std::vector<InstanceScore3d> per_instance;  // scene, then inst_id order
};

// The file must match the scenes (CheckEstimatesMatch); this only scores.
Score3d ScoreEstimates(const EstimatesFile& estimates,
                       const std::map<int, SceneAnnotations>& scenes);

// Per-instance scores as JSON (for result files) and the summary metrics
// {"O3D", "angle_deg", "position_mm", "estimable", "estimated", "failed"}.
nlohmann::json MetricsJson(const Score3d& score);
nlohmann::json PerInstanceJson(const Score3d& score);

}  // namespace occ
