// occbench's scene files beside BOP's (SPEC sections 2 and 3).
//
//   scene_gt_ellipse.json   {"IM": [{"Q": [Qx, Qy, Ql] | null,
//                                    "ellipse": [cx, cy, a, b, theta] | null,
//                                    "inst_id": i, "s": s | null,
//                                    "visib_fract": f}, ...]}
//     one entry per entry of scene_gt.json's list for that image, in the
//     same order. ellipse is the instance's projected MVEE (null when the
//     ellipsoid is not wholly in front of the camera); Q is the visible
//     square of bbox_visib (null without visible pixels); s = Ql / El (null
//     when either is null).
//   scene_gt_ellipsoid.json [{"R": [9], "axes": [3], "center": [3],
//                             "inst_id": i, "obj_id": id}, ...]
//     one entry per instance, inst_id equal to its index, world frame (mm).
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dataset/json_util.h"
#include "geometry/ellipse.h"
#include "geometry/ellipsoid.h"
#include "geometry/offsets.h"

namespace occ {

struct GtEllipse {
  int inst_id = 0;
  std::optional<Ellipse> ellipse;  // canonical
  std::optional<Square> q;         // visible square Q
  std::optional<double> s;         // Ql / El
  double visib_fract = 0;
};
using SceneGtEllipse = std::map<int, std::vector<GtEllipse>>;  // by im_id

struct InstanceEllipsoid {
  int inst_id = 0;
  int obj_id = 1;
  Ellipsoid ellipsoid;  // world frame, canonical
};
using SceneGtEllipsoid = std::vector<InstanceEllipsoid>;  // by inst_id

std::string EncodeSceneGtEllipse(const SceneGtEllipse& ellipses);
SceneGtEllipse DecodeSceneGtEllipse(const std::string& text, const std::string& file);

std::string EncodeSceneGtEllipsoid(const SceneGtEllipsoid& ellipsoids);
SceneGtEllipsoid DecodeSceneGtEllipsoid(const std::string& text, const std::string& file);

SceneGtEllipse ReadSceneGtEllipse(const std::filesystem::path& path);
SceneGtEllipsoid ReadSceneGtEllipsoid(const std::filesystem::path& path);

// Shared with models_info.json: {"R": [9], "axes": [3], "center": [3]}.
Json EllipsoidToJson(const Ellipsoid& e, const JsonOut& out, const std::string& field);
Ellipsoid EllipsoidFromJson(const JsonField& f);

}  // namespace occ
