// JSON reading with validation, and deterministic JSON writing.
//
// Reading: ParseJson names the file and, for syntax errors, the field being
// read (so a Python-written NaN or Infinity is reported at its field).
// JsonField wraps a value with the file it came from and its path in it
// ("3[1].cam_R_m2c": image "3", GT 1, member cam_R_m2c); every accessor
// throws occ::Error kBadInput naming the file, that path and what was
// expected ("expected a list of 9 finite numbers, found null"). Unknown
// members are ignored, as BOP readers do (dataset files may come from other
// BOP tools); configs and method files, where an unknown key is a user's
// typo, use strict_json.h instead.
//
// Limits (README, Input limits): ParseJson refuses values nested deeper than
// kMaxJsonDepth lists and objects (before anything recursive touches them)
// and any object with a key given twice (nlohmann would keep the last one
// silently), each a BadInput naming the file and the field.
//
// Writing: bop_toolkit's save_json layout (one top-level member or element
// per line, each written compactly with sorted keys), but with members in the
// caller's order (image ids numerically: "0", "1", ..., "10"). Doubles are
// written by nlohmann's round-trip formatter; writers refuse non-finite
// values (nlohmann would write null) with a kFailure naming the field.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dataset/atomic_io.h"

namespace occ {

using Json = nlohmann::json;

inline constexpr int kMaxJsonDepth = 256;

Json ParseJson(const std::string& text, const std::string& file);
Json LoadJsonFile(const std::filesystem::path& path, const ReadLimit& limit = kAnyFileLimit);

// Whether s is well-formed UTF-8 (what a JSON string must hold; nlohmann
// throws type_error.316 when asked to write anything else).
bool IsUtf8(std::string_view s);

// "{\n  \"k\": v,\n  ...\n}\n" and "[\n  v,\n  ...\n]\n".
std::string DumpMemberLines(const std::vector<std::pair<std::string, Json>>& members);
std::string DumpElementLines(const std::vector<Json>& elements);

class JsonField {
 public:
  JsonField(const Json& value, std::string file, std::string path = "")
      : value_(&value), file_(std::move(file)), path_(std::move(path)) {}

  const Json& json() const { return *value_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

  bool IsNull() const { return value_->is_null(); }
  // A required member of an object.
  JsonField operator[](const std::string& key) const;
  // An optional member; nullopt when absent.
  std::optional<JsonField> Find(const std::string& key) const;
  // A list's size and elements.
  size_t Size() const;
  JsonField At(size_t i) const;
  // An object whose keys are decimal ids ("0", "12"; no sign, no leading
  // zeros), in numeric order.
  std::vector<std::pair<int, JsonField>> IdMembers() const;

  double Number() const;  // finite
  double NumberIn(double lo, double hi) const;
  int64_t Integer(int64_t lo = std::numeric_limits<int64_t>::min(),
                  int64_t hi = std::numeric_limits<int64_t>::max()) const;
  int Int(int lo = std::numeric_limits<int>::min(), int hi = std::numeric_limits<int>::max()) const;
  uint64_t Uint64() const;
  std::string String() const;

  // A list of exactly N finite numbers.
  template <int N>
  Eigen::Matrix<double, N, 1> Vector() const {
    Eigen::Matrix<double, N, 1> v;
    ReadNumbers(N, v.data());
    return v;
  }
  // A list of 9 finite numbers, row-major.
  Eigen::Matrix3d Matrix3() const;
  // A rotation: Matrix3 with R^T R = I within tol and det R > 0.
  Eigen::Matrix3d Rotation(double tol = 1e-5) const;

  [[noreturn]] void Fail(const std::string& expected) const;

 private:
  void ReadNumbers(int n, double* out) const;
  std::string Child(const std::string& key) const;

  const Json* value_;
  std::string file_;
  std::string path_;
};

// Checked conversions for writers (kFailure naming file and field).
class JsonOut {
 public:
  explicit JsonOut(std::string file) : file_(std::move(file)) {}

  Json Number(double v, const std::string& field) const;
  // Row-major list of the matrix's entries.
  template <typename Derived>
  Json Matrix(const Eigen::MatrixBase<Derived>& m, const std::string& field) const {
    Json out = Json::array();
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      for (Eigen::Index c = 0; c < m.cols(); ++c) {
        out.push_back(Number(static_cast<double>(m(r, c)), field));
      }
    }
    return out;
  }
  [[noreturn]] void Fail(const std::string& field, const std::string& message) const;

 private:
  std::string file_;
};

}  // namespace occ
