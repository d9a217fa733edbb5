#include "dataset/strict_json.h"

#include <cmath>

namespace occ {

JsonReader::JsonReader(const nlohmann::json& j, std::string file, std::string path)
    : j_(j), file_(std::move(file)), path_(std::move(path)) {
  if (!j_.is_object()) {
    throw BadInput(file_, path_.empty() ? "(top level)" : path_, "expected a JSON object");
  }
}

std::string JsonReader::FieldPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

Error JsonReader::Bad(const std::string& key, const std::string& expected) const {
  return BadInput(file_, FieldPath(key), expected);
}

bool JsonReader::Has(const std::string& key) const {
  used_.insert(key);
  return j_.contains(key) && !j_.at(key).is_null();
}

const nlohmann::json& JsonReader::Field(const std::string& key) const {
  used_.insert(key);
  if (!j_.contains(key)) throw Bad(key, "missing (required field)");
  return j_.at(key);
}

namespace {

double FiniteNumber(const nlohmann::json& v, const JsonReader& r, const std::string& key) {
  if (!v.is_number()) throw r.Bad(key, "expected a number, got " + ShortValue(v.dump()));
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw r.Bad(key, "expected a finite number");
  return x;
}

}  // namespace

double JsonReader::Number(const std::string& key) { return FiniteNumber(Field(key), *this, key); }

double JsonReader::Number(const std::string& key, double fallback) {
  return Has(key) ? Number(key) : fallback;
}

double JsonReader::Positive(const std::string& key, double fallback) {
  const double x = Number(key, fallback);
  if (!(x > 0)) throw Bad(key, "expected a positive number");
  return x;
}

int64_t JsonReader::Integer(const std::string& key) {
  const nlohmann::json& v = Field(key);
  if (!v.is_number_integer()) throw Bad(key, "expected an integer, got " + ShortValue(v.dump()));
  return v.get<int64_t>();
}

int64_t JsonReader::Integer(const std::string& key, int64_t fallback, int64_t min, int64_t max) {
  const int64_t x = Has(key) ? Integer(key) : fallback;
  if (x < min || x > max) {
    throw Bad(key, "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
                       "], got " + std::to_string(x));
  }
  return x;
}

std::string JsonReader::String(const std::string& key) {
  const nlohmann::json& v = Field(key);
  if (!v.is_string()) throw Bad(key, "expected a string, got " + ShortValue(v.dump()));
  return v.get<std::string>();
}

std::string JsonReader::String(const std::string& key, const std::string& fallback) {
  return Has(key) ? String(key) : fallback;
}

std::string JsonReader::Choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& allowed) {
  const std::string s = String(key, fallback);
  for (const std::string& a : allowed)
    if (a == s) return s;
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw Bad(key, "expected one of: " + list + "; got \"" + ShortValue(s) + "\"");
}

bool JsonReader::Bool(const std::string& key, bool fallback) {
  if (!Has(key)) return fallback;
  const nlohmann::json& v = Field(key);
  if (!v.is_boolean()) throw Bad(key, "expected true or false, got " + ShortValue(v.dump()));
  return v.get<bool>();
}

std::vector<double> JsonReader::Numbers(const std::string& key, size_t size) {
  const nlohmann::json& v = Field(key);
  if (!v.is_array() || v.size() != size) {
    throw Bad(key, "expected an array of " + std::to_string(size) + " numbers, got " +
                       ShortValue(v.dump()));
  }
  std::vector<double> out;
  for (size_t i = 0; i < size; ++i)
    out.push_back(FiniteNumber(v[i], *this, key + "[" + std::to_string(i) + "]"));
  return out;
}

std::optional<std::vector<double>> JsonReader::OptionalNumbers(const std::string& key,
                                                               size_t size) {
  if (!Has(key)) return std::nullopt;
  return Numbers(key, size);
}

std::pair<double, double> JsonReader::Range(const std::string& key,
                                            std::pair<double, double> fallback) {
  if (!Has(key)) return fallback;
  const nlohmann::json& v = Field(key);
  if (v.is_number()) {
    const double x = FiniteNumber(v, *this, key);
    return {x, x};
  }
  const std::vector<double> r = Numbers(key, 2);
  if (r[0] > r[1]) throw Bad(key, "expected [min, max] with min <= max");
  return {r[0], r[1]};
}

JsonReader JsonReader::Object(const std::string& key) {
  const nlohmann::json& v = Field(key);
  if (!v.is_object()) throw Bad(key, "expected a JSON object, got " + ShortValue(v.dump()));
  return JsonReader(v, file_, FieldPath(key));
}

std::optional<JsonReader> JsonReader::OptionalObject(const std::string& key) {
  if (!Has(key)) return std::nullopt;
  return Object(key);
}

std::vector<JsonReader> JsonReader::Array(const std::string& key) {
  const nlohmann::json& v = Field(key);
  if (!v.is_array()) throw Bad(key, "expected an array, got " + ShortValue(v.dump()));
  std::vector<JsonReader> out;
  for (size_t i = 0; i < v.size(); ++i) {
    const std::string p = FieldPath(key) + "[" + std::to_string(i) + "]";
    if (!v[i].is_object()) throw BadInput(file_, p, "expected a JSON object");
    out.emplace_back(v[i], file_, p);
  }
  return out;
}

void JsonReader::CheckNoUnknownKeys() const {
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (used_.count(it.key()) == 0) {
      std::string known;
      for (const std::string& k : used_) known += (known.empty() ? "" : ", ") + k;
      throw Bad(ShortValue(it.key()), "unknown key (known keys here: " + known + ")");
    }
  }
}

}  // namespace occ
