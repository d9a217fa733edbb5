// dataset.json: the configuration as resolved (every default filled in), the
// seed and the occbench version that wrote the dataset.
//
//   {"config": {...}, "format": "occbench-dataset/1",
//    "occbench_version": "0.1.0+abc", "seed": 42}
//
// A dataset made by `annotate` from a BOP dataset also holds "source" (an
// object: "kind": "bop", what was derived and how; generator/bop_annotate.h)
// and a config of its name, split and image size only.
//
// Written indented, keys sorted (nlohmann's std::map order), so equal
// configurations give equal bytes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "dataset/json_util.h"

namespace occ {

inline constexpr char kDatasetFormat[] = "occbench-dataset/1";

struct DatasetInfo {
  Json config = Json::object();
  uint64_t seed = 0;
  std::string occbench_version;
  Json source;  // null: none (written only when set)
};

// The scenes that "source" marks as not static (annotate: objects moved, or
// no common world frame), with the reason; empty for generated datasets.
std::map<int, std::string> NonStaticScenes(const DatasetInfo& info);
// What `estimate` and `score --estimates` print on stderr for those scenes of
// the dataset folder (its dataset.json), a line each; "" for none.
std::string NonStaticSceneNotes(const std::filesystem::path& dataset);

std::string EncodeDatasetInfo(const DatasetInfo& info);
// BadInput naming the file and field; a different "format" is refused.
DatasetInfo DecodeDatasetInfo(const std::string& text, const std::string& file);
DatasetInfo ReadDatasetInfo(const std::filesystem::path& path);

}  // namespace occ
