// Strict reading of JSON inputs that users write (configs): every field is read
// through a reader that knows the file and the field's path, so a missing
// field, a wrong type or an unknown key becomes an occ::Error (kBadInput)
// naming the file, the field ("layout.radius_mm", "detections[3].bbox") and
// what was expected. Unlike JsonField (dataset/json_util.h), which reads our
// own files and ignores unknown members as BOP readers do, JsonReader refuses
// unknown keys (a misspelt option must not be silently ignored) and fills
// in defaults.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "util/error.h"

namespace occ {

class JsonReader {
 public:
  JsonReader(const nlohmann::json& j, std::string file, std::string path = "");

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const nlohmann::json& json() const { return j_; }
  bool Has(const std::string& key) const;

  // Required and optional fields (numbers must be finite).
  double Number(const std::string& key);
  double Number(const std::string& key, double fallback);
  double Positive(const std::string& key, double fallback);
  int64_t Integer(const std::string& key);
  int64_t Integer(const std::string& key, int64_t fallback, int64_t min, int64_t max);
  std::string String(const std::string& key);
  std::string String(const std::string& key, const std::string& fallback);
  // One of the allowed strings.
  std::string Choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed);
  bool Bool(const std::string& key, bool fallback);
  // A fixed-size array of finite numbers.
  std::vector<double> Numbers(const std::string& key, size_t size);
  std::optional<std::vector<double>> OptionalNumbers(const std::string& key, size_t size);
  // A range: a number x (meaning [x, x]) or [lo, hi] with lo <= hi.
  std::pair<double, double> Range(const std::string& key, std::pair<double, double> fallback);

  // Sub-readers for objects and arrays of objects.
  JsonReader Object(const std::string& key);
  std::optional<JsonReader> OptionalObject(const std::string& key);
  std::vector<JsonReader> Array(const std::string& key);

  // Throws for any key of this object that was never asked for.
  void CheckNoUnknownKeys() const;

  // An error about field `key` of this object.
  Error Bad(const std::string& key, const std::string& expected) const;

 private:
  const nlohmann::json& Field(const std::string& key) const;
  std::string FieldPath(const std::string& key) const;

  const nlohmann::json& j_;
  std::string file_, path_;
  mutable std::set<std::string> used_;
};

}  // namespace occ
