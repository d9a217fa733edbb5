// Detections files, "occbench-detections/1" (SPEC section 5):
//
//   {"format": "occbench-detections/1", "method": "ellipse-unc",
//    "dataset": "<sha256 of the dataset's MANIFEST.sha256 bytes>",
//    "params": {...},                                 optional, free-form
//    "detections": [{"scene_id": 0, "im_id": 3, "obj_id": 1, "score": 0.9,
//                    "bbox": [x, y, w, h],      ("category": "cup" instead
//                                                of "obj_id")
//                    "ellipse": [cx, cy, a, b, theta],       optional
//                    "Q": [Qx, Qy, Ql],                      optional
//                    "offsets": [dx, dy, da, db, dtheta, ds], optional
//                    "sigma": [6], "sigma_obs": s,           optional
//                    "inst_id": i}, ...]}                    optional
//
// Each detection carries exactly one of obj_id (a BOP object id, >= 1) and
// category (a models_info.json category, for detectors that cannot tell a
// model's variants apart; SPEC section 6): both or neither is BadInput
// naming the entry's field, and so is a file whose detections mix the two
// (naming the first entry that differs from detections[0]).
//
// Pixels and radians (SPEC section 2). offsets are paper eq. 1 on Q and need
// Q; sigma (standard deviations of the offsets) needs offsets. When ellipse,
// Q and offsets are all given they must describe the same ellipse (IoU
// within 1e-6 of 1). An ellipse is read with any a, b > 0 and returned
// canonical. Reading is strict: a wrong format tag, unknown keys, a missing
// field, wrong types, non-finite numbers (a Python-written NaN is not JSON),
// axes <= 0, negative box sides and negative sigmas are BadInput naming the
// file and the entry's field ("detections[3].ellipse").
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dataset/json_util.h"
#include "dataset/scene_io.h"
#include "geometry/ellipse.h"
#include "geometry/offsets.h"

namespace occ {

inline constexpr char kDetectionsFormat[] = "occbench-detections/1";

struct Detection {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;        // >= 1, or 0 when category is given
  std::string category;  // non-empty, or empty when obj_id is given
  double score = 1;
  Eigen::Vector4d bbox = Eigen::Vector4d::Zero();  // [x, y, w, h], w, h >= 0
  std::optional<Ellipse> ellipse;                  // canonical
  std::optional<Square> q;
  std::optional<Offsets> offsets;
  std::optional<std::array<double, 6>> sigma;  // >= 0
  std::optional<double> sigma_obs;             // >= 0
  std::optional<int> inst_id;
};

struct DetectionsFile {
  std::string method;
  std::string dataset;  // sha256 hex
  Json params = Json::object();
  std::vector<Detection> detections;
};

// One entry per line, in the caller's order, keys sorted; kFailure naming
// the entry for a non-finite number.
std::string EncodeDetections(const DetectionsFile& f);
DetectionsFile DecodeDetections(const std::string& text, const std::string& file);

// WriteFileAtomic of EncodeDetections.
void WriteDetections(const std::filesystem::path& path, const DetectionsFile& f);
DetectionsFile ReadDetections(const std::filesystem::path& path);

// True when the file's detections carry categories (decoded files never mix).
bool CarriesCategories(const DetectionsFile& f);

// Checks the file against a dataset: the "dataset" hash, and for every entry
// that its scene and image exist, its obj_id is one of the dataset's objects
// (its category one of `categories`, the dataset's models' categories, which
// must be given for a file that CarriesCategories) and, when given, its
// inst_id is an instance shown in that image (a GT entry of scene_gt.json
// for the image) with the same obj_id (or of that category). BadInput naming
// `file` and the entry ("detections[3].im_id", "detections[3].category").
void CheckDetectionsMatch(const DetectionsFile& f, const std::string& file,
                          const std::string& dataset_hash,
                          const std::map<int, SceneAnnotations>& scenes,
                          const std::map<int, std::string>* categories = nullptr);

// The ellipse a scorer uses for a detection: its ellipse, else the ellipse
// of its offsets on Q, else InscribedEllipse of its box.
Ellipse DetectionEllipse(const Detection& d);

// The axis-aligned ellipse inscribed in the pixels of a box in BOP's
// convention (bbox_visib: x, y the first pixel's centre, w, h the distance to
// the last one's, so the pixels cover [x - 0.5, x + w + 0.5]): centre
// (x + w/2, y + h/2), semi-axes (w + 1)/2 and (h + 1)/2.
Ellipse InscribedEllipse(const Eigen::Vector4d& bbox);

}  // namespace occ
