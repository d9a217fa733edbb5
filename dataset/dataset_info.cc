#include "dataset/dataset_info.h"

#include "dataset/atomic_io.h"
#include "geometry/error.h"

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
  try {
    return j.dump(2) + "\n";
  } catch (const Json::type_error& e) {  // invalid UTF-8 in a string
    throw Error(Error::Kind::kFailure, "dataset.json", "config",
                std::string("cannot write: ") + e.what());
  }
}

DatasetInfo DecodeDatasetInfo(const std::string& text,
                              const std::string& file) {
  const Json root = ParseJson(text, file);
  const JsonField f(root, file);
  const JsonField format = f["format"];
  if (format.String() != kDatasetFormat) {
    throw BadInput(file, format.path(),
                   std::string("expected \"") + kDatasetFormat + "\", found " +
                       format.json().dump());
  }
  DatasetInfo info;
  const JsonField config = f["config"];
  if (!config.json().is_object()) config.Fail("an object");
  info.config = config.json();
  info.seed = f["seed"].Uint64();
  info.occbench_version = f["occbench_version"].String();
  return info;
}

DatasetInfo ReadDatasetInfo(const std::filesystem::path& path) {
  return DecodeDatasetInfo(ReadFileBytes(path), path.string());
}

}  // namespace occ
