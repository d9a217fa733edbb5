#include "dataset/estimates_file.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <regex>
#include <set>

#include "dataset/atomic_io.h"
#include "dataset/dataset_info.h"
#include "dataset/layout.h"
#include "dataset/method_file.h"
#include "dataset/strict_json.h"
#include "util/error.h"

namespace occ {
namespace {

Json IdList(const std::vector<int>& ids) {
  Json j = Json::array();
  for (int id : ids) j.push_back(id);
  return j;
}

// A list of non-negative integer ids, strictly increasing.
std::vector<int> ReadIds(JsonReader& r, const std::string& key) {
  if (!r.Has(key)) throw r.Bad(key, "missing (required field)");
  const Json& v = r.json()[key];
  if (!v.is_array()) throw r.Bad(key, "expected a list of image ids");
  std::vector<int> out;
  for (const Json& x : v) {
    if (!x.is_number_integer() || x.get<int64_t>() < 0 || x.get<int64_t>() > INT32_MAX) {
      throw r.Bad(key, "expected non-negative integer image ids, got " + x.dump());
    }
    const int id = x.get<int>();
    if (!out.empty() && id <= out.back()) {
      throw r.Bad(key, "expected increasing image ids without repeats");
    }
    out.push_back(id);
  }
  return out;
}

int ReadId(JsonReader& r, const std::string& key) {
  return static_cast<int>(r.Integer(key, 0, 0, INT32_MAX));
}

// The instance an estimate or a failure is of: scene_id, inst_id and obj_id,
// each required (a missing one is reported before any is read).
void ReadInstanceKey(JsonReader& r, int* scene_id, int* inst_id, int* obj_id) {
  for (const char* k : {"scene_id", "inst_id", "obj_id"}) {
    if (!r.Has(k)) throw r.Bad(k, "missing (required field)");
  }
  *scene_id = ReadId(r, "scene_id");
  *inst_id = ReadId(r, "inst_id");
  *obj_id = ReadId(r, "obj_id");
}

EstimateEntry ReadEntry(JsonReader& r) {
  EstimateEntry e;
  ReadInstanceKey(r, &e.scene_id, &e.inst_id, &e.obj_id);
  const std::vector<double> c = r.Numbers("center", 3);
  const std::vector<double> a = r.Numbers("axes", 3);
  const std::vector<double> R = r.Numbers("R", 9);
  e.ellipsoid.center = Eigen::Vector3d(c[0], c[1], c[2]);
  e.ellipsoid.axes = Eigen::Vector3d(a[0], a[1], a[2]);
  if (!(a[2] > 0 && a[0] >= a[1] && a[1] >= a[2])) {
    throw r.Bad("axes", "expected 3 positive semi-axis lengths, descending");
  }
  for (int i = 0; i < 9; ++i) e.ellipsoid.R(i / 3, i % 3) = R[i];
  const Eigen::Matrix3d& M = e.ellipsoid.R;
  if ((M.transpose() * M - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-5 ||
      !(M.determinant() > 0)) {
    throw r.Bad("R", "expected a rotation matrix (row-major, det +1)");
  }
  // Within the 1e-5 accepted above but not a rotation to the writers' 1e-6:
  // the nearest rotation, so that what was read is canonical (found by
  // fuzz_estimates: such a file read, then failed to be written back).
  if (!IsCanonical(e.ellipsoid)) e.ellipsoid = Canonical(e.ellipsoid);
  e.views_used = ReadIds(r, "views_used");
  r.CheckNoUnknownKeys();
  return e;
}

FailedEstimate ReadFailed(JsonReader& r) {
  FailedEstimate f;
  ReadInstanceKey(r, &f.scene_id, &f.inst_id, &f.obj_id);
  f.reason = r.String("reason");
  f.views_used = r.Has("views_used") ? ReadIds(r, "views_used") : std::vector<int>{};
  r.CheckNoUnknownKeys();
  return f;
}

}  // namespace

std::string EncodeEstimates(const EstimatesFile& f) {
  const JsonOut out("estimates");
  std::string s = "{\n";
  s += "  \"format\": " + Json(kEstimatesFormat).dump() + ",\n";
  s += "  \"method\": " + Json(f.method).dump() + ",\n";
  s += "  \"dataset\": " + Json(f.dataset).dump() + ",\n";
  s += "  \"params\": " + f.params.dump() + ",\n";
  s += "  \"views\": [";
  bool first = true;
  for (const auto& [scene_id, ids] : f.views) {
    Json j;
    j["scene_id"] = scene_id;
    j["im_ids"] = IdList(ids);
    s += std::string(first ? "\n" : ",\n") + "    " + j.dump();
    first = false;
  }
  s += first ? "],\n" : "\n  ],\n";
  s += "  \"estimates\": [";
  for (size_t i = 0; i < f.estimates.size(); ++i) {
    const EstimateEntry& e = f.estimates[i];
    const std::string field = "estimates[" + std::to_string(i) + "]";
    if (!IsCanonical(e.ellipsoid, 1e-6)) {
      out.Fail(field, "ellipsoid is not canonical");
    }
    Json j;
    j["scene_id"] = e.scene_id;
    j["inst_id"] = e.inst_id;
    j["obj_id"] = e.obj_id;
    j["center"] = out.Matrix(e.ellipsoid.center, field + ".center");
    j["axes"] = out.Matrix(e.ellipsoid.axes, field + ".axes");
    j["R"] = out.Matrix(e.ellipsoid.R, field + ".R");
    j["views_used"] = IdList(e.views_used);
    s += std::string(i ? ",\n" : "\n") + "    " + j.dump();
  }
  s += f.estimates.empty() ? "],\n" : "\n  ],\n";
  s += "  \"failed\": [";
  for (size_t i = 0; i < f.failed.size(); ++i) {
    const FailedEstimate& e = f.failed[i];
    Json j;
    j["scene_id"] = e.scene_id;
    j["inst_id"] = e.inst_id;
    j["obj_id"] = e.obj_id;
    j["reason"] = e.reason;
    j["views_used"] = IdList(e.views_used);
    s += std::string(i ? ",\n" : "\n") + "    " + j.dump();
  }
  s += f.failed.empty() ? "]\n" : "\n  ]\n";
  return s + "}\n";
}

EstimatesFile DecodeEstimates(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  JsonReader r(root, file);
  EstimatesFile f;
  CheckFormatTag(r, kEstimatesFormat);
  f.method = r.String("method");
  f.dataset = r.String("dataset");
  if (!std::regex_match(f.dataset, std::regex("[0-9a-f]{64}"))) {
    throw r.Bad("dataset", "expected the 64 hex digits of a sha256");
  }
  if (std::optional<JsonReader> p = r.OptionalObject("params")) {
    f.params = p->json();
  }
  if (r.Has("views")) {
    for (JsonReader& v : r.Array("views")) {
      const int scene_id = ReadId(v, "scene_id");
      if (f.views.count(scene_id)) {
        throw v.Bad("scene_id", "scene listed twice");
      }
      f.views[scene_id] = ReadIds(v, "im_ids");
      v.CheckNoUnknownKeys();
    }
  }
  std::set<std::pair<int, int>> seen;
  auto once = [&](JsonReader& e, int scene_id, int inst_id) {
    if (!seen.insert({scene_id, inst_id}).second) {
      throw e.Bad("inst_id", "instance " + std::to_string(inst_id) + " of scene " +
                                 std::to_string(scene_id) + " appears more than once");
    }
  };
  for (JsonReader& e : r.Array("estimates")) {
    f.estimates.push_back(ReadEntry(e));
    once(e, f.estimates.back().scene_id, f.estimates.back().inst_id);
  }
  if (r.Has("failed")) {
    for (JsonReader& e : r.Array("failed")) {
      f.failed.push_back(ReadFailed(e));
      once(e, f.failed.back().scene_id, f.failed.back().inst_id);
    }
  }
  r.CheckNoUnknownKeys();
  return f;
}

void WriteEstimates(const std::filesystem::path& path, const EstimatesFile& f) {
  WriteFileAtomic(path, EncodeEstimates(f));
}

EstimatesFile ReadEstimates(const std::filesystem::path& path) {
  return DecodeEstimates(ReadFileBytes(path, kMethodFileLimit), path.string());
}

namespace {

// Whether `path` is a folder; a path that cannot be examined (ELOOP: a
// symbolic link loop; EACCES) is bad input naming it, never a
// filesystem_error (exit 1). A dangling link is simply no folder.
bool IsFolder(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {
    throw BadInput(path.string(), "", "cannot read this path: " + ec.message());
  }
  return std::filesystem::is_directory(st);
}

// The entries of a folder, sorted; a listing error is bad input naming it.
std::vector<std::filesystem::path> Entries(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  std::filesystem::directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) out.push_back(it->path());
  if (ec) throw BadInput(dir.string(), "", "cannot list this folder: " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::map<int, std::filesystem::path> ListScenes(const std::filesystem::path& dataset) {
  namespace fs = std::filesystem;
  if (!IsFolder(dataset)) {
    throw BadInput(dataset.string(), "", "not a dataset folder");
  }
  std::vector<fs::path> splits;
  const fs::path info = dataset / kDatasetJsonName;
  if (fs::exists(fs::symlink_status(info))) {
    const DatasetInfo di = ReadDatasetInfo(info);
    if (di.config.contains("split") && di.config["split"].is_string()) {
      const std::string split = di.config["split"].get<std::string>();
      if (split.empty() || split.size() > 100 ||
          split.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                  "0123456789_-") != std::string::npos) {
        throw BadInput(info.string(), "config.split",
                       "expected a folder name of 1 to 100 letters, digits, "
                       "'_' or '-', got \"" +
                           ShortValue(split) + "\"");
      }
      splits.push_back(dataset / split);
    }
  }
  const std::regex scene_name("[0-9]{6,}");
  auto holds_scenes = [&](const fs::path& dir) {
    for (const fs::path& e : Entries(dir)) {
      if (std::regex_match(e.filename().string(), scene_name) && IsFolder(e)) return true;
    }
    return false;
  };
  if (splits.empty()) {
    for (const fs::path& e : Entries(dataset)) {
      if (IsFolder(e) && holds_scenes(e)) splits.push_back(e);
    }
  }
  if (splits.size() != 1 || !IsFolder(splits[0])) {
    throw BadInput(dataset.string(), "", "expected exactly one split folder of scene folders");
  }
  std::map<int, fs::path> out;
  for (const fs::path& e : Entries(splits[0])) {
    const std::string name = e.filename().string();
    if (std::regex_match(name, scene_name) && IsFolder(e)) {
      if (name.size() > 9) {
        throw BadInput(e.string(), "", "expected a scene folder of at most 9 digits");
      }
      out[std::stoi(name)] = e;
    }
  }
  if (out.empty()) {
    throw BadInput(splits[0].string(), "", "no scene folders");
  }
  return out;
}

std::map<int, SceneAnnotations> ReadAllScenes(const std::filesystem::path& dataset) {
  std::map<int, SceneAnnotations> out;
  for (const auto& [scene_id, dir] : ListScenes(dataset)) {
    out[scene_id] = ReadSceneAnnotations(dir);
  }
  return out;
}

std::pair<int, int> DatasetImageSize(const std::filesystem::path& dataset) {
  const std::filesystem::path info = dataset / kDatasetJsonName;
  if (!std::filesystem::exists(info)) return {0, 0};
  const DatasetInfo di = ReadDatasetInfo(info);
  const Json& c = di.config;
  if (c.contains("width") && c.contains("height") && c["width"].is_number_integer() &&
      c["height"].is_number_integer()) {
    return {c["width"].get<int>(), c["height"].get<int>()};
  }
  return {0, 0};
}

void CheckEstimatesMatch(const EstimatesFile& f, const std::string& file,
                         const std::string& dataset_hash,
                         const std::map<int, SceneAnnotations>& scenes) {
  CheckSameDataset(f.dataset, file, dataset_hash);
  auto check_views = [&](const std::string& field, int scene_id, const std::vector<int>& ids) {
    const SceneAnnotations& s = scenes.at(scene_id);
    for (int id : ids) {
      if (!s.camera.count(id)) {
        throw BadInput(
            file, field,
            "image " + std::to_string(id) + " is not in scene " + std::to_string(scene_id));
      }
    }
  };
  auto check = [&](const std::string& field, int scene_id, int inst_id, int obj_id,
                   const std::vector<int>& views) {
    auto it = scenes.find(scene_id);
    if (it == scenes.end()) {
      throw BadInput(file, field + ".scene_id",
                     "scene " + std::to_string(scene_id) + " is not in the dataset");
    }
    const SceneGtEllipsoid& gt = it->second.ellipsoids;
    if (inst_id >= static_cast<int>(gt.size())) {
      throw BadInput(file, field + ".inst_id",
                     "scene " + std::to_string(scene_id) + " has " + std::to_string(gt.size()) +
                         " instances, no " + std::to_string(inst_id));
    }
    if (gt[inst_id].obj_id != obj_id) {
      throw BadInput(file, field + ".obj_id",
                     "instance " + std::to_string(inst_id) + " is object " +
                         std::to_string(gt[inst_id].obj_id) + ", not " + std::to_string(obj_id));
    }
    check_views(field + ".views_used", scene_id, views);
  };
  for (const auto& [scene_id, ids] : f.views) {
    if (!scenes.count(scene_id)) {
      throw BadInput(file, "views", "scene " + std::to_string(scene_id) + " is not in the dataset");
    }
    check_views("views", scene_id, ids);
  }
  for (size_t i = 0; i < f.estimates.size(); ++i) {
    const EstimateEntry& e = f.estimates[i];
    check("estimates[" + std::to_string(i) + "]", e.scene_id, e.inst_id, e.obj_id, e.views_used);
  }
  for (size_t i = 0; i < f.failed.size(); ++i) {
    const FailedEstimate& e = f.failed[i];
    check("failed[" + std::to_string(i) + "]", e.scene_id, e.inst_id, e.obj_id, e.views_used);
  }
}

}  // namespace occ
