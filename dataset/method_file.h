// What every method file shares (SPEC section 5: detections, estimates and
// results are JSON objects with "format", "method" and "dataset"): the
// checks of the format tag and of the dataset a file was made for.
#pragma once

#include <string>

#include "dataset/strict_json.h"

namespace occ {

// BadInput on field "format" unless r's "format" is exactly `expected`.
void CheckFormatTag(JsonReader& r, const std::string& expected);

// BadInput on field "dataset" of `file` unless `made_for` (the file's
// "dataset") equals `dataset_hash` (DatasetHash of the dataset at hand).
void CheckSameDataset(const std::string& made_for, const std::string& file,
                      const std::string& dataset_hash);

}  // namespace occ
