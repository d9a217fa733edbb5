#include "dataset/dataset_writer.h"

#include <tbb/parallel_for.h>

#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "dataset/sha256.h"
#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

DatasetWriter::DatasetWriter(const fs::path& out, bool force, std::string split)
    : staged_(out, force, kDatasetJsonName), split_(std::move(split)) {}

fs::path DatasetWriter::SceneDir(int scene_id) const {
  return occ::SceneDir(root(), split_, scene_id);
}

fs::path DatasetWriter::CreateSceneDir(int scene_id, const std::vector<std::string>& subfolders) {
  const fs::path dir = SceneDir(scene_id);
  fs::create_directories(dir);
  for (const std::string& sub : subfolders) fs::create_directories(dir / sub);
  return dir;
}

void DatasetWriter::Record(const std::string& rel, const std::string& sha256) {
  if (!known_.emplace(rel, sha256).second)
    throw BadInput(staged_.target().string(), rel, "cannot write: two sources give this file");
}

void DatasetWriter::MakeParent(const fs::path& path) {
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec)
    throw Error(Error::Kind::kFailure, path.parent_path().string(), "",
                "cannot create folder: " + ec.message());
}

void DatasetWriter::WriteBytes(const std::string& rel, std::string_view bytes) {
  Record(rel, Sha256Hex(bytes));
  const fs::path to = root() / rel;
  MakeParent(to);
  WriteFile(to, bytes);
}

void DatasetWriter::PlaceFile(const fs::path& from, const std::string& rel,
                              const std::string& sha256) {
  Record(rel, sha256);
  const fs::path to = root() / rel;
  MakeParent(to);
  LinkOrCopyFile(from, to);
}

namespace {

std::string Rel(const fs::path& root, const fs::path& path) {
  return path.lexically_relative(root).generic_string();
}

}  // namespace

void DatasetWriter::AddScene(int scene_id, const SceneAnnotations& scene,
                             std::vector<CocoImage> images,
                             std::map<int, std::vector<CocoAnnotation>> annotations) {
  const fs::path dir = SceneDir(scene_id);
  fs::create_directories(dir);
  WriteSceneAnnotations(dir, scene);
  for (const char* name : {kSceneCameraName, kSceneGtName, kSceneGtInfoName, kSceneGtEllipseName,
                           kSceneGtEllipsoidName})
    Record(Rel(root(), dir / name), "");
  if (split_ == kTestSplitName)
    targets_[scene_id] = SceneTestTargets(scene_id, scene.gt, scene.gt_info);
  // One scene's COCO entries as the COCO export writes them.
  std::vector<CocoAnnotation> list;
  for (CocoImage& im : images) {
    im.id = CocoImageId(scene_id, im.im_id);
    im.scene_id = scene_id;
    auto it = annotations.find(im.im_id);
    if (it == annotations.end()) continue;
    for (CocoAnnotation& a : it->second) {
      a.image_id = im.id;
      list.push_back(std::move(a));
    }
    annotations.erase(it);
  }
  if (!annotations.empty())
    throw Error(Error::Kind::kFailure, Rel(root(), dir), "",
                "COCO annotations of image " + std::to_string(annotations.begin()->first) +
                    ", which the scene's COCO images do not list");
  const Json part = BuildCocoInstances(images, list, {}, Json::object());
  AddPlacedScene(scene_id, part.at("images").get<std::vector<Json>>(),
                 part.at("annotations").get<std::vector<Json>>());
}

void DatasetWriter::AddPlacedScene(int scene_id, std::vector<Json> coco_images,
                                   std::vector<Json> coco_annotations) {
  if (split_ == kTestSplitName && !targets_.count(scene_id)) {
    const fs::path dir = SceneDir(scene_id);
    targets_[scene_id] = SceneTestTargets(scene_id, ReadSceneGt(dir / kSceneGtName),
                                          ReadSceneGtInfo(dir / kSceneGtInfoName));
  }
  auto& [images, annotations] = coco_[scene_id];
  coco_image_count_ += static_cast<int>(coco_images.size());
  coco_annotation_count_ += static_cast<int>(coco_annotations.size());
  for (Json& j : coco_images) images.push_back(std::move(j));
  for (Json& j : coco_annotations) annotations.push_back(std::move(j));
}

void DatasetWriter::SetModelsInfo(const ModelsInfo& info) { models_info_ = info; }
void DatasetWriter::SetCamera(const CameraInfo& camera) { camera_ = camera; }
void DatasetWriter::SetCocoHeader(const std::vector<CocoCategory>& categories, const Json& info) {
  Json head = BuildCocoInstances({}, {}, categories, info);
  SetCocoHeader(std::move(head.at("categories")), std::move(head.at("info")));
}
void DatasetWriter::SetCocoHeader(Json categories, Json info) {
  coco_header_ = std::make_pair(std::move(categories), std::move(info));
}
void DatasetWriter::SetDatasetInfo(const DatasetInfo& info) { dataset_info_ = info; }

std::string DatasetWriter::Finish() {
  if (finished_) throw Failure("DatasetWriter::Finish called twice");
  finished_ = true;
  const std::string models_info_rel = std::string(kModelsDirName) + "/" + kModelsInfoName;
  if (models_info_) WriteBytes(models_info_rel, EncodeModelsInfo(*models_info_));
  // models_eval/: the files of models/ again, unless placed by the caller.
  const std::string models_prefix = std::string(kModelsDirName) + "/";
  const std::string eval_prefix = std::string(kModelsEvalDirName) + "/";
  bool has_eval = false;
  std::vector<std::pair<std::string, std::string>> models;
  for (const auto& [rel, hash] : known_) {
    if (rel.compare(0, eval_prefix.size(), eval_prefix) == 0) has_eval = true;
    if (rel.compare(0, models_prefix.size(), models_prefix) == 0 &&
        rel.find('/', models_prefix.size()) == std::string::npos)
      models.emplace_back(rel.substr(models_prefix.size()), hash);
  }
  if (!has_eval) {
    fs::create_directories(root() / kModelsEvalDirName);
    for (const auto& [name, hash] : models)
      PlaceFile(root() / kModelsDirName / name, eval_prefix + name, hash);
  }
  if (camera_) WriteBytes(kCameraJsonName, EncodeCameraInfo(*camera_));
  if (split_ == kTestSplitName) {
    std::vector<TestTarget> all;
    for (const auto& [scene, t] : targets_) all.insert(all.end(), t.begin(), t.end());
    WriteBytes(kTestTargetsName, EncodeTestTargets(std::move(all)));
  }
  if (coco_header_) {
    Json coco;
    coco["categories"] = coco_header_->first;
    coco["info"] = coco_header_->second;
    Json& images = coco["images"] = Json::array();
    Json& annotations = coco["annotations"] = Json::array();
    int64_t next_id = 1;
    for (auto& [scene, part] : coco_) {
      for (Json& im : part.first) images.push_back(std::move(im));
      for (Json& a : part.second) {
        a["id"] = next_id++;
        annotations.push_back(std::move(a));
      }
    }
    coco_.clear();
    WriteBytes(CocoInstancesPath("", split_).generic_string(), coco.dump() + "\n");
  }
  if (dataset_info_) WriteBytes(kDatasetJsonName, EncodeDatasetInfo(*dataset_info_));
  for (const std::string rel :
       {std::string(kDatasetJsonName), std::string(kCameraJsonName), models_info_rel})
    if (!known_.count(rel))
      throw Error(Error::Kind::kFailure, (root() / rel).string(), "",
                  "the dataset writer was given no " + rel);

  // The manifest: every file under the root; those written here or placed
  // with a hash are not read again.
  const std::vector<std::string> paths = ListDatasetFiles(root());
  std::vector<ManifestEntry> entries(paths.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    if (paths[i].find_first_of("\n\r\\") != std::string::npos)
      throw Error(Error::Kind::kFailure, (root() / paths[i]).string(), "",
                  "file names with newlines or backslashes are not allowed in a dataset");
    entries[i].path = paths[i];
    auto it = known_.find(paths[i]);
    if (it != known_.end()) entries[i].sha256 = it->second;
  }
  tbb::parallel_for(size_t{0}, entries.size(), [&](size_t i) {
    if (entries[i].sha256.empty()) entries[i].sha256 = Sha256FileHex(root() / entries[i].path);
  });
  const std::string manifest = FormatManifest(entries);
  WriteFile(root() / kManifestName, manifest);
  return Sha256Hex(manifest);
}

void DatasetWriter::WriteUnlisted(const std::string& rel, std::string_view bytes) {
  if (!finished_) throw Failure("DatasetWriter::WriteUnlisted before Finish");
  WriteFile(root() / rel, bytes);
}

void DatasetWriter::Commit() {
  if (!finished_) throw Failure("DatasetWriter::Commit before Finish");
  staged_.Commit();
}

}  // namespace occ
