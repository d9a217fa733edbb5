#include "dataset/json_util.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <set>

#include "dataset/atomic_io.h"
#include "util/error.h"

namespace occ {

namespace {

// A first pass over the text as nlohmann's SAX handler, building nothing:
// it names the field of a syntax error and enforces what nlohmann's parser
// does not, the nesting limit (deeper values would overflow the stack of the
// recursive code that later copies, merges or dumps them) and unique keys in
// every object. (A parse callback could do the same while building the value,
// but nlohmann's callback parser rescans the enclosing list after every
// object it ends: quadratic, 97 s against 1.5 s for 300,000 detections.)
class JsonChecker {
 public:
  explicit JsonChecker(const std::string& file) : file_(file) {}

  bool null() { return Value(); }
  bool boolean(bool) { return Value(); }
  bool number_integer(Json::number_integer_t) { return Value(); }
  bool number_unsigned(Json::number_unsigned_t) { return Value(); }
  bool number_float(Json::number_float_t, const std::string&) { return Value(); }
  bool string(Json::string_t&) { return Value(); }
  bool binary(Json::binary_t&) { return Value(); }
  bool start_object(std::size_t) { return Open(false); }
  bool start_array(std::size_t) { return Open(true); }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }
  bool key(Json::string_t& k) {
    if (frames_.empty()) return true;
    Frame& f = frames_.back();
    f.key = k;
    if (!f.keys.insert(k).second) {
      throw BadInput(file_, Path(), "duplicate key (a key may appear once in an object)");
    }
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const Json::exception& e) {
    // parse_error, out_of_range (1e999)
    std::string what = e.what();
    const size_t bracket = what.find("] ");
    if (what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos) {
      what = what.substr(bracket + 2);
    }
    throw BadInput(file_, Path(), "not valid JSON: " + what);
  }

 private:
  struct Frame {
    bool array;
    long index;
    std::string key;
    std::set<std::string> keys;  // of an object, so far
  };

  bool Value() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
    return true;
  }
  bool Open(bool array) {
    Value();
    // frames_ holds the lists and objects around this one.
    if (frames_.size() >= static_cast<size_t>(kMaxJsonDepth)) {
      throw BadInput(file_, ShortValue(Path()),
                     "nested deeper than " + std::to_string(kMaxJsonDepth) +
                         " levels (the JSON nesting depth limit)");
    }
    frames_.push_back({array, -1, "", {}});
    return true;
  }
  bool Close() {
    if (!frames_.empty()) frames_.pop_back();
    return true;
  }

  // The path of the value being read when the error struck.
  std::string Path() const {
    std::string out;
    for (size_t i = 0; i < frames_.size(); ++i) {
      const Frame& f = frames_[i];
      if (f.array) {
        // The innermost list's failing element has not been counted yet.
        const long index = i + 1 == frames_.size() ? f.index + 1 : f.index;
        out += "[" + std::to_string(index) + "]";
      } else if (!f.key.empty()) {
        if (!out.empty()) out += ".";
        out += ShortValue(f.key);
      }
    }
    return out;
  }

  const std::string& file_;
  std::vector<Frame> frames_;
};

std::string Quote(const std::string& key) { return Json(key).dump(); }

}  // namespace

Json ParseJson(const std::string& text, const std::string& file) {
  JsonChecker checker(file);
  Json::sax_parse(text, &checker);  // throws BadInput for what it refuses
  return Json::parse(text);         // the same grammar: valid here
}

Json LoadJsonFile(const std::filesystem::path& path, const ReadLimit& limit) {
  return ParseJson(ReadFileBytes(path, limit), path.string());
}

bool IsUtf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    size_t n;
    uint32_t cp;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      n = 1, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3, cp = c & 0x07;
    } else {
      return false;
    }
    if (i + n >= s.size()) return false;  // cut short
    for (size_t k = 1; k <= n; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    // Overlong forms, surrogates and code points past U+10FFFF.
    static constexpr uint32_t kMin[4] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
      return false;
    }
    i += n + 1;
  }
  return true;
}

std::string DumpMemberLines(const std::vector<std::pair<std::string, Json>>& members) {
  std::string out = "{\n";
  for (size_t i = 0; i < members.size(); ++i) {
    out += "  " + Quote(members[i].first) + ": " + members[i].second.dump();
    out += i + 1 < members.size() ? ",\n" : "\n";
  }
  return out + "}\n";
}

std::string DumpElementLines(const std::vector<Json>& elements) {
  std::string out = "[\n";
  for (size_t i = 0; i < elements.size(); ++i) {
    out += "  " + elements[i].dump();
    out += i + 1 < elements.size() ? ",\n" : "\n";
  }
  return out + "]\n";
}

std::string JsonField::Child(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void JsonField::Fail(const std::string& expected) const {
  throw BadInput(file_, path_,
                 "expected " + expected + ", found " + std::string(value_->type_name()));
}

JsonField JsonField::operator[](const std::string& key) const {
  if (!value_->is_object()) Fail("an object with member \"" + key + "\"");
  const auto it = value_->find(key);
  if (it == value_->end()) {
    throw BadInput(file_, Child(key), "missing required field");
  }
  return JsonField(*it, file_, Child(key));
}

std::optional<JsonField> JsonField::Find(const std::string& key) const {
  if (!value_->is_object()) Fail("an object");
  const auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  return JsonField(*it, file_, Child(key));
}

size_t JsonField::Size() const {
  if (!value_->is_array()) Fail("a list");
  return value_->size();
}

JsonField JsonField::At(size_t i) const {
  if (!value_->is_array() || i >= value_->size()) Fail("a longer list");
  return JsonField((*value_)[i], file_, path_ + "[" + std::to_string(i) + "]");
}

std::vector<std::pair<int, JsonField>> JsonField::IdMembers() const {
  if (!value_->is_object()) Fail("an object keyed by decimal ids");
  std::vector<std::pair<int, JsonField>> out;
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    const std::string& key = it.key();
    const bool digits = !key.empty() && key.size() <= 9 &&
                        key.find_first_not_of("0123456789") == std::string::npos &&
                        (key.size() == 1 || key[0] != '0');
    if (!digits) {
      throw BadInput(file_, Child(key), "expected a decimal id as key (\"0\", \"1\", ...)");
    }
    out.emplace_back(std::stoi(key), JsonField(*it, file_, Child(key)));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

double JsonField::Number() const {
  if (!value_->is_number()) Fail("a finite number");
  const double v = value_->get<double>();
  if (!std::isfinite(v)) Fail("a finite number");
  return v;
}

double JsonField::NumberIn(double lo, double hi) const {
  const double v = Number();
  if (!(v >= lo && v <= hi)) {
    throw BadInput(file_, path_,
                   "expected a number in [" + Json(lo).dump() + ", " + Json(hi).dump() +
                       "], found " + ShortValue(value_->dump()));
  }
  return v;
}

int64_t JsonField::Integer(int64_t lo, int64_t hi) const {
  if (!value_->is_number_integer()) Fail("an integer");
  bool in_range;
  int64_t v = 0;
  if (value_->is_number_unsigned()) {
    const uint64_t u = value_->get<uint64_t>();
    in_range = u <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
    v = static_cast<int64_t>(u);
  } else {
    v = value_->get<int64_t>();
    in_range = true;
  }
  if (!in_range || v < lo || v > hi) {
    throw BadInput(file_, path_,
                   "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                       "], found " + ShortValue(value_->dump()));
  }
  return v;
}

int JsonField::Int(int lo, int hi) const { return static_cast<int>(Integer(lo, hi)); }

uint64_t JsonField::Uint64() const {
  if (!value_->is_number_integer() ||
      (!value_->is_number_unsigned() && value_->get<int64_t>() < 0)) {
    Fail("a non-negative integer");
  }
  return value_->get<uint64_t>();
}

std::string JsonField::String() const {
  if (!value_->is_string()) Fail("a string");
  return value_->get<std::string>();
}

void JsonField::ReadNumbers(int n, double* out) const {
  const std::string expected = "a list of " + std::to_string(n) + " finite numbers";
  if (!value_->is_array() || value_->size() != static_cast<size_t>(n)) {
    if (value_->is_array()) {
      throw BadInput(file_, path_,
                     expected + ", found a list of " + std::to_string(value_->size()));
    }
    Fail(expected);
  }
  for (int i = 0; i < n; ++i) {
    const Json& x = (*value_)[i];
    if (!x.is_number() || !std::isfinite(x.get<double>())) {
      throw BadInput(
          file_, path_,
          expected + ", found " + ShortValue(x.dump()) + " at index " + std::to_string(i));
    }
    out[i] = x.get<double>();
  }
}

Eigen::Matrix3d JsonField::Matrix3() const {
  double v[9];
  ReadNumbers(9, v);
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = v[3 * r + c];
  }
  return m;
}

Eigen::Matrix3d JsonField::Rotation(double tol) const {
  const Eigen::Matrix3d R = Matrix3();
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(err <= tol) || R.determinant() <= 0) {
    throw BadInput(file_, path_,
                   "expected a rotation matrix (row-major, R^T R = I, det R "
                   "= +1)");
  }
  return R;
}

Json JsonOut::Number(double v, const std::string& field) const {
  if (!std::isfinite(v)) Fail(field, "non-finite value " + std::to_string(v));
  return Json(v);
}

void JsonOut::Fail(const std::string& field, const std::string& message) const {
  throw Error(Error::Kind::kFailure, file_, field, "cannot write: " + message);
}

}  // namespace occ
