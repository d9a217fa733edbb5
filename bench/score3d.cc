#include "bench/score3d.h"

#include <cmath>
#include <set>

#include "geometry/iou.h"

namespace occ {

Score3d ScoreEstimates(const EstimatesFile& estimates,
                       const std::map<int, SceneAnnotations>& scenes) {
  std::map<std::pair<int, int>, const EstimateEntry*> by_instance;
  for (const EstimateEntry& e : estimates.estimates) {
    by_instance[{e.scene_id, e.inst_id}] = &e;
  }
  std::map<std::pair<int, int>, const FailedEstimate*> failures;
  for (const FailedEstimate& f : estimates.failed) {
    failures[{f.scene_id, f.inst_id}] = &f;
  }
  Score3d out;
  double sum_o3d = 0, sum_angle = 0, sum_pos = 0;
  for (const auto& [scene_id, scene] : scenes) {
    // The views the estimation could use.
    std::set<int> allowed;
    auto sel = estimates.views.find(scene_id);
    if (sel != estimates.views.end()) {
      allowed.insert(sel->second.begin(), sel->second.end());
    } else {
      for (const auto& [im_id, cam] : scene.camera) allowed.insert(im_id);
    }
    std::vector<int> usable(scene.ellipsoids.size(), 0);
    for (const auto& [im_id, list] : scene.gt_ellipse) {
      if (!allowed.count(im_id)) continue;
      for (const GtEllipse& g : list) {
        if (g.ellipse && g.visib_fract >= kMinEstimableVisibility && g.inst_id >= 0 &&
            g.inst_id < static_cast<int>(usable.size())) {
          ++usable[g.inst_id];
        }
      }
    }
    for (const InstanceEllipsoid& gt : scene.ellipsoids) {
      InstanceScore3d s;
      s.scene_id = scene_id;
      s.inst_id = gt.inst_id;
      s.obj_id = gt.obj_id;
      s.usable_views = usable[gt.inst_id];
      s.estimable = s.usable_views >= kMinEstimableViews;
      auto it = by_instance.find({scene_id, gt.inst_id});
      if (it != by_instance.end()) {
        const Ellipsoid& e = it->second->ellipsoid;
        s.estimated = true;
        s.O3D = 100 * EllipsoidIoU(gt.ellipsoid, e);
        s.angle_deg = MajorAxisAngle(gt.ellipsoid, e) * 180 / kPi;
        s.position_mm = (gt.ellipsoid.center - e.center).norm();
      } else {
        auto f = failures.find({scene_id, gt.inst_id});
        s.reason = f != failures.end() ? f->second->reason : "no estimate";
      }
      ++out.instances;
      if (s.estimable) {
        ++out.estimable;
        sum_o3d += s.O3D;
        if (s.estimated) {
          ++out.estimated;
          sum_angle += s.angle_deg;
          sum_pos += s.position_mm;
        } else {
          ++out.failed;
        }
      }
      out.per_instance.push_back(s);
    }
  }
  if (out.estimable > 0) out.O3D = sum_o3d / out.estimable;
  if (out.estimated > 0) {
    out.angle_deg = sum_angle / out.estimated;
    out.position_mm = sum_pos / out.estimated;
  }
  return out;
}

nlohmann::json MetricsJson(const Score3d& s) {
  nlohmann::json j;
  j["O3D"] = s.O3D;
  j["angle_deg"] = s.angle_deg;
  j["position_mm"] = s.position_mm;
  j["instances"] = s.instances;
  j["estimable"] = s.estimable;
  j["estimated"] = s.estimated;
  j["failed"] = s.failed;
  return j;
}

nlohmann::json PerInstanceJson(const Score3d& score) {
  nlohmann::json list = nlohmann::json::array();
  for (const InstanceScore3d& s : score.per_instance) {
    nlohmann::json j;
    j["scene_id"] = s.scene_id;
    j["inst_id"] = s.inst_id;
    j["obj_id"] = s.obj_id;
    j["usable_views"] = s.usable_views;
    j["estimable"] = s.estimable;
    j["estimated"] = s.estimated;
    if (s.estimated) {
      j["O3D"] = s.O3D;
      j["angle_deg"] = s.angle_deg;
      j["position_mm"] = s.position_mm;
    } else {
      j["O3D"] = 0.0;
      j["reason"] = s.reason;
    }
    list.push_back(std::move(j));
  }
  return list;
}

}  // namespace occ
