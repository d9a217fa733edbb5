#include "estimator/tracks.h"

#include <set>

#include "util/error.h"

namespace occ {
namespace {

Observation ToObservation(const Detection& d, const Camera& camera) {
  Observation o;
  o.im_id = d.im_id;
  o.camera = camera;
  o.bbox = d.bbox;
  o.ellipse = d.ellipse;
  o.q = d.q;
  // Q is the square of the visible box (SPEC section 2) when not given.
  if (!o.q && d.bbox(2) > 0 && d.bbox(3) > 0) o.q = SquareFromBox(d.bbox);
  o.offsets = d.offsets;
  if (!o.offsets && o.ellipse && o.q) {
    o.offsets = OffsetsFromEllipse(*o.ellipse, *o.q);
  }
  o.sigma = d.sigma;
  o.sigma_obs = d.sigma_obs;
  return o;
}

}  // namespace

TrackSet BuildTracks(const std::vector<Detection>& detections,
                     const std::map<int, SceneAnnotations>& scenes, const ViewSelection& selection,
                     EstimationMethod method, int width, int height, const std::string& file) {
  if (const std::string p = selection.Problem(); !p.empty()) {
    throw BadInput("", "views", p);
  }
  TrackSet out;
  std::map<int, std::set<int>> kept;
  std::map<std::pair<int, int>, size_t> first_track;  // (scene, inst) -> index
  for (const auto& [scene_id, scene] : scenes) {
    std::vector<int> ids;
    for (const auto& [im_id, cam] : scene.camera) ids.push_back(im_id);
    out.views[scene_id] = SelectViews(ids, selection, scene_id);
    kept[scene_id].insert(out.views[scene_id].begin(), out.views[scene_id].end());
    for (const InstanceEllipsoid& inst : scene.ellipsoids) {
      Track t;
      t.scene_id = scene_id;
      t.inst_id = inst.inst_id;
      t.obj_id = inst.obj_id;
      t.width = width;
      t.height = height;
      first_track[{scene_id, inst.inst_id}] = out.tracks.size();
      out.tracks.push_back(std::move(t));
    }
  }
  // Best detection per (track, image).
  std::map<std::pair<size_t, int>, size_t> best;
  for (size_t i = 0; i < detections.size(); ++i) {
    const Detection& d = detections[i];
    const std::string field = "detections[" + std::to_string(i) + "]";
    auto scene = scenes.find(d.scene_id);
    if (scene == scenes.end()) {
      throw BadInput(file, field + ".scene_id",
                     "scene " + std::to_string(d.scene_id) + " is not in the dataset");
    }
    if (!scene->second.camera.count(d.im_id)) {
      throw BadInput(
          file, field + ".im_id",
          "image " + std::to_string(d.im_id) + " is not in scene " + std::to_string(d.scene_id));
    }
    if (!d.inst_id) {
      ++out.unassociated;
      continue;
    }
    const SceneGtEllipsoid& gt = scene->second.ellipsoids;
    if (*d.inst_id < 0 || *d.inst_id >= static_cast<int>(gt.size())) {
      throw BadInput(
          file, field + ".inst_id",
          "scene " + std::to_string(d.scene_id) + " has no instance " + std::to_string(*d.inst_id));
    }
    if (gt[*d.inst_id].obj_id != d.obj_id) {
      throw BadInput(file, field + ".obj_id",
                     "instance " + std::to_string(*d.inst_id) + " is object " +
                         std::to_string(gt[*d.inst_id].obj_id) + ", not " +
                         std::to_string(d.obj_id));
    }
    if (!kept[d.scene_id].count(d.im_id)) {
      ++out.outside_views;
      continue;
    }
    const Observation o = ToObservation(d, scene->second.camera.at(d.im_id).camera);
    if (const std::string miss = MissingInput(method, o); !miss.empty()) {
      throw BadInput(file, field + "." + miss,
                     std::string("method ") + ToString(method) + " needs it");
    }
    const size_t track = first_track.at({d.scene_id, *d.inst_id});
    auto [it, fresh] = best.try_emplace({track, d.im_id}, i);
    if (!fresh && d.score > detections[it->second].score) it->second = i;
  }
  for (const auto& [key, i] : best) {  // image order within each track
    const Detection& d = detections[i];
    out.tracks[key.first].views.push_back(
        ToObservation(d, scenes.at(d.scene_id).camera.at(d.im_id).camera));
  }
  return out;
}

}  // namespace occ
