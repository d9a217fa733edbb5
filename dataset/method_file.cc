#include "dataset/method_file.h"

#include "util/error.h"

namespace occ {

void CheckFormatTag(JsonReader& r, const std::string& expected) {
  const std::string format = r.String("format");
  if (format != expected) {
    throw r.Bad("format", "expected \"" + expected + "\", got \"" + format + "\"");
  }
}

void CheckSameDataset(const std::string& made_for, const std::string& file,
                      const std::string& dataset_hash) {
  if (made_for != dataset_hash) {
    throw BadInput(file, "dataset",
                   "made for dataset " + made_for + ", not this one (" + dataset_hash + ")");
  }
}

}  // namespace occ
