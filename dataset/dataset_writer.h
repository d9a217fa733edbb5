// The one writer of occbench datasets (SPEC section 3): `generate`, `merge`
// and `annotate` write through it, so that what a dataset holds besides its
// image files (the scene JSON files, models, models_eval, camera.json,
// test_targets_bop19.json, the COCO export, dataset.json, MANIFEST.sha256)
// is assembled in one place and the same way whoever feeds it.
//
// Staging: the dataset is written into a StagedDirectory beside the target
// and renamed into place by Commit(); destroyed uncommitted (an exception) it
// leaves nothing under the target.
//
// Scenes may be added in any order; the COCO export lists images and
// annotations in (scene_id, im_id) order and numbers annotations 1, 2, ...
// in that order, test targets are sorted, the manifest is sorted by path. So
// a dataset written from shards (scenes added shard by shard) has the bytes
// of the one written in one process.
//
// Files the caller writes under root() itself (rgb, depth and mask PNGs) are
// hashed when the manifest is made; files written or placed through the
// writer with a known sha256 are not read again.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dataset/atomic_io.h"
#include "dataset/bop_dataset.h"
#include "dataset/coco.h"
#include "dataset/dataset_info.h"
#include "dataset/json_util.h"
#include "dataset/models.h"
#include "dataset/scene_io.h"

namespace occ {

class DatasetWriter {
 public:
  // Refuses an existing `out` unless force (StagedDirectory, with
  // dataset.json as the marker of an earlier output). split names the scene
  // folder's parent and the COCO file.
  DatasetWriter(const std::filesystem::path& out, bool force, std::string split);

  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // The staging folder: where the caller's own files go.
  const std::filesystem::path& root() const { return staged_.path(); }
  const std::string& split() const { return split_; }
  // root()/SPLIT/SSSSSS (not created).
  std::filesystem::path SceneDir(int scene_id) const;
  // Creates SceneDir(scene_id) and the given subfolders of it.
  std::filesystem::path CreateSceneDir(int scene_id, const std::vector<std::string>& subfolders);

  // A file at `rel` (relative to the root, '/'-separated): bytes written, or
  // `from` hard-linked or copied (LinkOrCopyFile). sha256: the file's hash
  // when known (merge: verified against the shard's manifest), else it is
  // hashed with the caller's files. Two files at one path: BadInput naming
  // the target and the path.
  void WriteBytes(const std::string& rel, std::string_view bytes);
  void PlaceFile(const std::filesystem::path& from, const std::string& rel,
                 const std::string& sha256 = "");

  // A scene written by the caller's annotations: the five scene JSON files
  // are written, the scene's test targets (split "test") and COCO entries
  // kept. The writer sets the COCO ids (image ids from CocoImageId, the
  // annotations' image_id from the key of `annotations`, their im_id).
  void AddScene(int scene_id, const SceneAnnotations& scene, std::vector<CocoImage> images,
                std::map<int, std::vector<CocoAnnotation>> annotations);
  // A scene whose files were placed (PlaceFile) already: its test targets
  // from the placed scene_gt.json and scene_gt_info.json; its COCO entries
  // as another dataset's COCO export holds them (JSON objects; "id" is
  // renumbered).
  void AddPlacedScene(int scene_id, std::vector<Json> coco_images,
                      std::vector<Json> coco_annotations);

  // models/: the PLY (and texture) files go through WriteBytes or
  // PlaceFile under "models/"; models_info.json is written from this.
  // models_eval/ holds the files of models/ again unless files were placed
  // under "models_eval/" (a BOP dataset's own).
  void SetModelsInfo(const ModelsInfo& info);
  void SetCamera(const CameraInfo& camera);
  // The COCO export's "categories" and "info".
  void SetCocoHeader(const std::vector<CocoCategory>& categories, const Json& info);
  void SetCocoHeader(Json categories, Json info);
  void SetDatasetInfo(const DatasetInfo& info);

  // Writes what was set (models_info.json, models_eval, camera.json,
  // test_targets_bop19.json for split "test", coco/instances_SPLIT.json,
  // dataset.json) and MANIFEST.sha256; returns the dataset hash. Each of
  // dataset.json, camera.json and models/models_info.json must be there by
  // then, set or placed (kFailure otherwise: the callers' mistake).
  std::string Finish();
  // After Finish: a file outside the manifest (a shard's completion record).
  void WriteUnlisted(const std::string& rel, std::string_view bytes);
  // Renames the staging folder into place.
  void Commit();

  int images() const { return coco_image_count_; }
  int coco_annotations() const { return coco_annotation_count_; }

 private:
  void Record(const std::string& rel, const std::string& sha256);
  void MakeParent(const std::filesystem::path& path);

  StagedDirectory staged_;
  std::string split_;
  std::map<std::string, std::string> known_;        // rel -> sha256 ("" unknown)
  std::map<int, std::vector<TestTarget>> targets_;  // by scene
  std::map<int, std::pair<std::vector<Json>, std::vector<Json>>> coco_;  // by scene
  int coco_image_count_ = 0, coco_annotation_count_ = 0;
  std::optional<ModelsInfo> models_info_;
  std::optional<CameraInfo> camera_;
  std::optional<std::pair<Json, Json>> coco_header_;
  std::optional<DatasetInfo> dataset_info_;
  bool finished_ = false;
};

}  // namespace occ
