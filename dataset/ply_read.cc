#include "dataset/ply_read.h"

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>

#include "dataset/atomic_io.h"
#include "util/error.h"

namespace occ {
namespace {

enum class Format { kAscii, kLittle, kBig };

struct Property {
  std::string name;
  int size = 0;     // bytes of the scalar (or of the list's items)
  char kind = 'f';  // 'i' signed, 'u' unsigned, 'f' floating
  bool list = false;
  int count_size = 0;
  char count_kind = 'u';
};

struct Element {
  std::string name;
  int64_t count = 0;
  std::vector<Property> properties;
};

bool ScalarType(const std::string& t, int* size, char* kind) {
  static const struct {
    const char* name;
    int size;
    char kind;
  } kTypes[] = {{"char", 1, 'i'},  {"int8", 1, 'i'},    {"uchar", 1, 'u'},  {"uint8", 1, 'u'},
                {"short", 2, 'i'}, {"int16", 2, 'i'},   {"ushort", 2, 'u'}, {"uint16", 2, 'u'},
                {"int", 4, 'i'},   {"int32", 4, 'i'},   {"uint", 4, 'u'},   {"uint32", 4, 'u'},
                {"float", 4, 'f'}, {"float32", 4, 'f'}, {"double", 8, 'f'}, {"float64", 8, 'f'}};
  for (const auto& k : kTypes)
    if (t == k.name) {
      *size = k.size;
      *kind = k.kind;
      return true;
    }
  return false;
}

// One binary scalar as a double.
double ReadBinary(const char* p, int size, char kind, bool swap) {
  unsigned char b[8];
  std::memcpy(b, p, size);
  if (swap)
    for (int i = 0; i < size / 2; ++i) std::swap(b[i], b[size - 1 - i]);
  switch (kind) {
    case 'f':
      if (size == 4) {
        float f;
        std::memcpy(&f, b, 4);
        return f;
      } else {
        double d;
        std::memcpy(&d, b, 8);
        return d;
      }
    case 'i':
      if (size == 1) return static_cast<int8_t>(b[0]);
      if (size == 2) {
        int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      } else {
        int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
    default:
      if (size == 1) return b[0];
      if (size == 2) {
        uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      } else {
        uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
  }
}

}  // namespace

std::vector<Eigen::Vector3d> ReadPlyVertices(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string bytes = ReadFileBytes(path);
  // Header.
  size_t pos = 0;
  auto next_line = [&](std::string* line) {
    if (pos >= bytes.size()) return false;
    size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    *line = bytes.substr(pos, end - pos);
    if (!line->empty() && line->back() == '\r') line->pop_back();
    pos = end + 1;
    return true;
  };
  std::string line;
  if (!next_line(&line) || line != "ply")
    throw BadInput(file, "header", "not a PLY file (the first line is not \"ply\")");
  Format format = Format::kAscii;
  bool have_format = false, ended = false;
  std::vector<Element> elements;
  while (next_line(&line)) {
    std::istringstream in(line);
    std::string word;
    in >> word;
    if (word == "format") {
      std::string f;
      in >> f;
      if (f == "ascii")
        format = Format::kAscii;
      else if (f == "binary_little_endian")
        format = Format::kLittle;
      else if (f == "binary_big_endian")
        format = Format::kBig;
      else
        throw BadInput(file, "header", "unknown PLY format \"" + ShortValue(f) + "\"");
      have_format = true;
    } else if (word == "element") {
      Element e;
      if (!(in >> e.name >> e.count) || e.count < 0)
        throw BadInput(file, "header", "malformed element line \"" + ShortValue(line) + "\"");
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw BadInput(file, "header", "a property before any element");
      Property p;
      std::string type;
      in >> type;
      if (type == "list") {
        std::string count_type, item_type;
        in >> count_type >> item_type >> p.name;
        p.list = true;
        if (!ScalarType(count_type, &p.count_size, &p.count_kind) || p.count_kind == 'f' ||
            !ScalarType(item_type, &p.size, &p.kind))
          throw BadInput(file, "header", "malformed list property \"" + ShortValue(line) + "\"");
      } else {
        in >> p.name;
        if (!ScalarType(type, &p.size, &p.kind))
          throw BadInput(file, "header", "unknown property type \"" + ShortValue(type) + "\"");
      }
      elements.back().properties.push_back(p);
    } else if (word == "end_header") {
      ended = true;
      break;
    } else if (word != "comment" && word != "obj_info" && !word.empty()) {
      throw BadInput(file, "header", "unknown header line \"" + ShortValue(line) + "\"");
    }
  }
  if (!have_format || !ended)
    throw BadInput(file, "header", have_format ? "no end_header" : "no format line");

  std::vector<Eigen::Vector3d> out;
  std::istringstream ascii(format == Format::kAscii ? bytes.substr(pos) : std::string());
  const bool swap = format == Format::kBig;  // hosts are little endian
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex";
    int xyz[3] = {-1, -1, -1};
    if (is_vertex) {
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const std::string& n = e.properties[k].name;
        const int axis = n == "x" ? 0 : n == "y" ? 1 : n == "z" ? 2 : -1;
        if (axis < 0) continue;
        if (e.properties[k].list)
          throw BadInput(file, "element vertex", "property " + n + " is a list");
        xyz[axis] = static_cast<int>(k);
      }
      for (int a = 0; a < 3; ++a)
        if (xyz[a] < 0)
          throw BadInput(file, "element vertex", std::string("no property ") + "xyz"[a]);
      out.resize(static_cast<size_t>(e.count));
    }
    for (int64_t i = 0; i < e.count; ++i) {
      const std::string field = e.name + " " + std::to_string(i);
      double values[3] = {0, 0, 0};
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        if (format == Format::kAscii) {
          double v = 0;
          int64_t n = 1;
          if (p.list && !(ascii >> n)) throw BadInput(file, field, "truncated");
          for (int64_t j = 0; j < n; ++j)
            if (!(ascii >> v)) throw BadInput(file, field, "truncated or not a number");
          for (int a = 0; a < 3; ++a)
            if (is_vertex && xyz[a] == static_cast<int>(k)) values[a] = v;
        } else {
          int64_t n = 1;
          if (p.list) {
            if (pos + p.count_size > bytes.size()) throw BadInput(file, field, "truncated");
            n = static_cast<int64_t>(ReadBinary(&bytes[pos], p.count_size, p.count_kind, swap));
            pos += p.count_size;
            if (n < 0) throw BadInput(file, field, "negative list length");
          }
          const uint64_t need = static_cast<uint64_t>(n) * p.size;
          if (need > bytes.size() - pos) throw BadInput(file, field, "truncated");
          if (is_vertex)
            for (int a = 0; a < 3; ++a)
              if (xyz[a] == static_cast<int>(k))
                values[a] = ReadBinary(&bytes[pos], p.size, p.kind, swap);
          pos += need;
        }
      }
      if (is_vertex) {
        for (int a = 0; a < 3; ++a)
          if (!std::isfinite(values[a])) throw BadInput(file, field, "a non-finite coordinate");
        out[static_cast<size_t>(i)] = {values[0], values[1], values[2]};
      }
    }
    if (is_vertex) break;  // nothing after the vertices is needed
  }
  if (out.empty()) throw BadInput(file, "element vertex", "no vertices");
  return out;
}

}  // namespace occ
