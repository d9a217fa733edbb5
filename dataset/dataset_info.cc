#include "dataset/dataset_info.h"

#include "dataset/atomic_io.h"
#include "util/error.h"

namespace occ {

std::string EncodeDatasetInfo(const DatasetInfo& info) {
  if (!info.config.is_object()) {
    throw Error(Error::Kind::kFailure, "dataset.json", "config",
                "cannot write: the configuration must be a JSON object");
  }
  Json j;
  j["config"] = info.config;
  j["format"] = kDatasetFormat;
  j["occbench_version"] = info.occbench_version;
  j["seed"] = info.seed;
  if (!info.source.is_null()) j["source"] = info.source;
  try {
    return j.dump(2) + "\n";
  } catch (const Json::type_error& e) {  // invalid UTF-8 in a string
    throw Error(Error::Kind::kFailure, "dataset.json", "config",
                std::string("cannot write: ") + e.what());
  }
}

DatasetInfo DecodeDatasetInfo(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  const JsonField f(root, file);
  const JsonField format = f["format"];
  if (format.String() != kDatasetFormat) {
    throw BadInput(
        file, format.path(),
        std::string("expected \"") + kDatasetFormat + "\", found " + format.json().dump());
  }
  DatasetInfo info;
  const JsonField config = f["config"];
  if (!config.json().is_object()) config.Fail("an object");
  info.config = config.json();
  info.seed = f["seed"].Uint64();
  info.occbench_version = f["occbench_version"].String();
  if (const auto source = f.Find("source")) {
    if (!source->json().is_object()) source->Fail("an object");
    info.source = source->json();
    if (const auto scenes = source->Find("scenes")) {
      for (const auto& [scene_id, s] : scenes->IdMembers()) {
        (void)scene_id;
        if (const auto st = s.Find("static"))
          if (!st->json().is_boolean()) st->Fail("true or false");
      }
    }
  }
  return info;
}

std::map<int, std::string> NonStaticScenes(const DatasetInfo& info) {
  std::map<int, std::string> out;
  if (!info.source.is_object() || !info.source.contains("scenes")) return out;
  const Json& scenes = info.source["scenes"];
  if (!scenes.is_object()) return out;
  for (const auto& [key, s] : scenes.items()) {
    if (!s.is_object() || !s.contains("static") || s["static"] != false) continue;
    int id = 0;
    try {
      id = std::stoi(key);
    } catch (const std::exception&) {
      continue;
    }
    out[id] = s.contains("note") && s["note"].is_string() ? s["note"].get<std::string>()
                                                          : std::string("not static");
  }
  return out;
}

std::string NonStaticSceneNotes(const std::filesystem::path& dataset) {
  const std::filesystem::path info = dataset / "dataset.json";
  if (!std::filesystem::exists(info)) return "";
  std::string out;
  for (const auto& [scene_id, note] : NonStaticScenes(ReadDatasetInfo(info))) {
    out += "occbench: note: scene " + std::to_string(scene_id) + " of " + dataset.string() +
           " is not static (" + note +
           "): unusable for multi-view estimation, its 3D results are not meaningful\n";
  }
  return out;
}

DatasetInfo ReadDatasetInfo(const std::filesystem::path& path) {
  return DecodeDatasetInfo(ReadFileBytes(path), path.string());
}

}  // namespace occ
