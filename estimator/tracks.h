// From a dataset's scenes and a list of 2D detections to one Track per
// instance: cameras from scene_camera.json, association by inst_id (SPEC
// section 5), the views kept by the view selection.
//
// Every instance of every scene gets a track (in scene, inst_id order), even
// with no detection: the estimator then reports it as failed with the
// reason. Detections without an inst_id cannot be associated and are
// skipped (counted); of several detections of one instance in one image the
// highest-scoring one is kept (the first on ties).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dataset/detections_file.h"
#include "dataset/scene_io.h"
#include "estimator/estimator.h"
#include "estimator/view_selection.h"

namespace occ {

struct TrackSet {
  std::vector<Track> tracks;
  std::map<int, std::vector<int>> views;  // scene_id -> kept im_ids
  int unassociated = 0;                   // detections without inst_id
  int outside_views = 0;                  // detections in views not kept
};

// BadInput naming `file` and "detections[i]" (its field) when a detection
// does not match the dataset (unknown scene, image or instance, obj_id not
// the instance's; CheckDetectionsMatch checks more) or lacks what `method`
// reads (MissingInput), and naming the option for an invalid selection. width
// and height: the image size (0 when unknown).
TrackSet BuildTracks(const std::vector<Detection>& detections,
                     const std::map<int, SceneAnnotations>& scenes, const ViewSelection& selection,
                     EstimationMethod method, int width, int height, const std::string& file);

}  // namespace occ
