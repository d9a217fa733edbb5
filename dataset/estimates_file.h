// Estimates files, "occbench-estimates/1" (SPEC section 5):
//
//   {"format": "occbench-estimates/1", "method": "evar-kl",
//    "dataset": "<sha256 of the dataset's MANIFEST.sha256 bytes>",
//    "params": {...},                          optional, free-form object
//    "views": [{"scene_id": 0, "im_ids": [0, 2, 4]}, ...],       optional
//    "estimates": [{"scene_id": 0, "inst_id": 3, "obj_id": 1,
//                   "center": [3], "axes": [3], "R": [9],
//                   "views_used": [0, 2, 4]}, ...],
//    "failed": [{"scene_id": 0, "inst_id": 4, "obj_id": 1,
//                "reason": "seen in 2 views, needs 3",
//                "views_used": [2, 4]}, ...]}                    optional
//
// World frame, mm; axes positive and descending, R row-major with column k
// the unit direction of axis k (a rotation). "views" records the views an
// estimation was allowed to use per scene (view selection: the scorer
// decides which instances are estimable from them; a scene not listed used
// all of its views); "failed" lists the instances a method gave up on, with
// the reason. Reading is strict: unknown keys, wrong types, non-finite
// numbers and duplicate instances are BadInput naming the file and the
// entry ("estimates[3].axes").
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dataset/json_util.h"
#include "dataset/scene_io.h"
#include "geometry/ellipsoid.h"

namespace occ {

inline constexpr char kEstimatesFormat[] = "occbench-estimates/1";

struct EstimateEntry {
  int scene_id = 0;
  int inst_id = 0;
  int obj_id = 0;
  Ellipsoid ellipsoid;  // canonical
  std::vector<int> views_used;
};

struct FailedEstimate {
  int scene_id = 0;
  int inst_id = 0;
  int obj_id = 0;
  std::string reason;
  std::vector<int> views_used;
};

struct EstimatesFile {
  std::string method;
  std::string dataset;                    // sha256 hex
  Json params = Json::object();           // how the estimates were made
  std::map<int, std::vector<int>> views;  // scene_id -> im_ids allowed
  std::vector<EstimateEntry> estimates;
  std::vector<FailedEstimate> failed;
};

// Entries one per line, in the caller's order; kFailure naming the entry for
// a non-canonical ellipsoid or a non-finite number.
std::string EncodeEstimates(const EstimatesFile& f);
EstimatesFile DecodeEstimates(const std::string& text, const std::string& file);

void WriteEstimates(const std::filesystem::path& path, const EstimatesFile& f);
EstimatesFile ReadEstimates(const std::filesystem::path& path);

// The scenes of a dataset: DATASET/SPLIT/SSSSSS folders, SPLIT from
// dataset.json's config.split when present, else the one folder holding
// scene folders (BadInput naming the dataset when there is none or several).
std::map<int, std::filesystem::path> ListScenes(const std::filesystem::path& dataset);

// Every scene's annotations (ReadSceneAnnotations), by scene id.
std::map<int, SceneAnnotations> ReadAllScenes(const std::filesystem::path& dataset);

// The image size from dataset.json's config (width, height); {0, 0} when
// the dataset does not say.
std::pair<int, int> DatasetImageSize(const std::filesystem::path& dataset);

// Checks the file against the dataset: its "dataset" hash, and for every
// entry that the scene exists, the inst_id is one of its instances with the
// same obj_id, and views_used (and "views") name images of the scene.
// BadInput naming `file` and the entry.
void CheckEstimatesMatch(const EstimatesFile& f, const std::string& file,
                         const std::string& dataset_hash,
                         const std::map<int, SceneAnnotations>& scenes);

}  // namespace occ
