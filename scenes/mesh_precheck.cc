#include "scenes/mesh_precheck.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "util/error.h"

namespace occ {
namespace {

constexpr size_t kHeaderBytes = 1 << 16;  // read at most this much
constexpr uint64_t kHuge = uint64_t{1} << 62;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A decimal count (saturating at kHuge); false when `s` is not one.
bool ParseCount(const std::string& s, uint64_t* out) {
  if (s.empty()) return false;
  uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = std::min(kHuge, v * 10 + static_cast<uint64_t>(c - '0'));
  }
  *out = v;
  return true;
}

uint64_t Times(uint64_t a, uint64_t b) {
  if (a == 0 || b == 0) return 0;
  return a > kHuge / b ? kHuge : a * b;
}

// Slack for files a little short of their counts (assimp reads some
// truncated ones, e.g. the test model PLY/pond.0.ply, 69 bytes short): only
// counts that need more than twice the file, plus 64 KiB, are refused; what
// assimp then allocates stays within a few times the file's size.
bool TooMany(uint64_t need, uint64_t size, uint64_t header) {
  const uint64_t data = size > header ? size - header : 0;
  return need > 2 * data + 65536;
}

[[noreturn]] void Refuse(const std::string& path, const std::string& what, uint64_t need,
                         uint64_t have) {
  throw BadInput(path, "header",
                 "declares " + what + ", which need at least " + std::to_string(need) +
                     " bytes, but the file has " + std::to_string(have) +
                     " (a truncated or corrupt file): refused before reading it");
}

// OFF: [ST][C][N][4][n]OFF, optional dimension (nOFF), then vertex, face and
// edge counts; '#' starts a comment. The magic may be left out (assimp then
// reads the counts first, as the format allows).
void CheckOff(const std::string& path, const std::string& head, uint64_t size) {
  std::istringstream in(head);
  std::vector<std::string> tokens;
  size_t consumed = 0;
  std::string line;
  while (tokens.size() < 5 && std::getline(in, line)) {
    consumed += line.size() + 1;
    const size_t hash = line.find('#');
    std::istringstream words(line.substr(0, hash));
    std::string w;
    while (words >> w) tokens.push_back(w);
  }
  if (tokens.empty()) return;
  const std::string magic = Lower(tokens[0]);
  size_t k = 0;  // no magic: assimp reads the counts from the start
  // (fuzz_mesh: "04\n0294096729555" made it allocate 32 GB for faces)
  if (magic.size() >= 3 && magic.compare(magic.size() - 3, 3, "off") == 0) {
    k = 1;
    const std::string prefix = tokens[0].substr(0, tokens[0].size() - 3);
    if (prefix.find('n') != std::string::npos) ++k;  // nOFF: the dimension first
  }
  // The counts as assimp reads them: the leading digits ("65000627429496729.0"
  // is 65000627429496729 to it, and made it allocate 63 GB: fuzz_mesh).
  auto leading = [](const std::string& t, uint64_t* out) {
    size_t n = 0;
    while (n < t.size() && t[n] >= '0' && t[n] <= '9') ++n;
    return ParseCount(t.substr(0, n), out);
  };
  uint64_t nv = 0, nf = 0;
  if (tokens.size() < k + 2 || !leading(tokens[k], &nv) || !leading(tokens[k + 1], &nf)) return;
  const uint64_t need = std::min(kHuge, Times(nv, 6) + Times(nf, 2));
  if (TooMany(need, size, consumed))
    Refuse(path, std::to_string(nv) + " vertices and " + std::to_string(nf) + " faces", need, size);
}

// The OFF header as assimp 5.2's reader takes it (OFFLoader.cpp), which the
// word-by-word check above does not: optional letters ST, C, N, 4 and n, then
// "OFF" with nothing needed after it, the dimension after an n, then the
// counts, each the digits where the reader stands, as a 32-bit unsigned that
// wraps. fuzz_mesh: "OFF2282\n2222000000000002 4" is, to assimp, the magic,
// 2282 vertices and 2,964,381,698 faces (2222000000000002 mod 2^32), and it
// allocated 47 GB; the words above are "OFF2282", no magic and no count.
void CheckOffAsAssimpReadsIt(const std::string& path, const std::string& head, uint64_t size) {
  const size_t end = head.size() + 1;  // assimp's buffer ends with a NUL
  auto at = [&](size_t i) { return i < head.size() ? head[i] : '\0'; };
  size_t p = 0;
  auto skip_spaces = [&] {
    while (at(p) == ' ' || at(p) == '\t' || at(p) == '\r' || at(p) == '\n') ++p;
  };
  auto next_token = [&] {  // spaces, line ends and '#' comment lines
    skip_spaces();
    while (p < end && (at(p) == '#' || at(p) == '\n' || at(p) == '\r')) {
      while (at(p) != '\r' && at(p) != '\n' && at(p) != '\0') ++p;
      while (at(p) == '\r' || at(p) == '\n') ++p;
      skip_spaces();
    }
  };
  auto count = [&] {  // strtoul10
    uint32_t v = 0;
    for (; at(p) >= '0' && at(p) <= '9'; ++p) v = v * 10 + static_cast<uint32_t>(at(p) - '0');
    return v;
  };
  next_token();
  if (p + 2 < end && at(p) == 'S' && at(p + 1) == 'T') p += 2;
  if (p + 1 < end && at(p) == 'C') ++p;
  if (p + 1 < end && at(p) == 'N') ++p;
  if (p + 1 < end && at(p) == '4') ++p;
  bool has_dimension = false;
  if (p + 1 < end && at(p) == 'n') has_dimension = true, ++p;
  if (p + 3 < end && at(p) == 'O' && at(p + 1) == 'F' && at(p + 2) == 'F') {
    p += 3;
    next_token();
  } else {
    next_token();
    if (p + 1 >= end || at(p) < '0' || at(p) > '9') return;  // assimp: "Header is invalid"
  }
  if (has_dimension) {
    if (count() > 3) return;  // assimp refuses it
    next_token();
  }
  next_token();
  const uint64_t nv = count();
  next_token();
  const uint64_t nf = count();
  const uint64_t need = Times(nv, 6) + Times(nf, 2);
  if (TooMany(need, size, p))
    Refuse(path,
           std::to_string(nv) + " vertices and " + std::to_string(nf) +
               " faces (as assimp reads the header)",
           need, size);
}

int PlyTypeBytes(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

// A header without an end_header line (in its first kHeaderBytes) makes
// assimp's PLY reader loop forever (found by fuzz_mesh: "ply", "format ascii
// 1.0" and nothing after it).
bool HasEndHeader(const std::string& head) {
  std::istringstream in(head);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string w;
    if (words >> w && w == "end_header") return true;
  }
  return false;
}

void CheckPly(const std::string& path, const std::string& head, uint64_t size) {
  if (!HasEndHeader(head)) {
    throw BadInput(path, "header",
                   "a PLY header without an end_header line in its first " +
                       std::to_string(kHeaderBytes) +
                       " bytes (a truncated or corrupt file): refused before reading it");
  }
  std::istringstream in(head);
  std::string line;
  bool ascii = true, ended = false;
  size_t consumed = 0;
  struct Element {
    std::string name;
    uint64_t count = 0;
    uint64_t min_bytes = 0;
  };
  std::vector<Element> elements;
  while (std::getline(in, line)) {
    consumed += line.size() + 1;
    std::istringstream words(line);
    std::string w;
    words >> w;
    if (w == "end_header") {
      ended = true;
      break;
    }
    if (w == "format") {
      std::string f;
      words >> f;
      ascii = f == "ascii";
    } else if (w == "element") {
      Element e;
      std::string n;
      words >> e.name >> n;
      if (!ParseCount(n, &e.count)) return;
      elements.push_back(e);
    } else if (w == "property" && !elements.empty()) {
      std::string type, count_type;
      words >> type;
      int bytes = 0;
      if (type == "list") {
        words >> count_type;
        bytes = PlyTypeBytes(count_type);
      } else {
        bytes = PlyTypeBytes(type);
      }
      if (bytes == 0) return;  // assimp says what is wrong
      elements.back().min_bytes += ascii ? 2 : static_cast<uint64_t>(bytes);
    }
  }
  if (!ended) return;
  uint64_t need = 0;
  std::string what;
  for (const Element& e : elements) {
    need = std::min(kHuge, need + Times(e.count, std::max<uint64_t>(1, e.min_bytes)));
    if (e.count > 0) what += (what.empty() ? "" : " and ") + std::to_string(e.count) + " " + e.name;
  }
  if (TooMany(need, size, consumed)) Refuse(path, what + " elements", need, size);
}

// The whole PLY file against its header, before assimp reads it: assimp
// 5.2's PLY reader crashes (SIGBUS, double free) or runs for minutes on files
// whose body does not match their header (fuzz_mesh, fuzz/open/fuzz_mesh):
// mangled ascii lines, lists longer than their line, face indices past the
// vertices. Checked: the header's grammar (ply, format, comment/obj_info,
// element NAME COUNT, each NAME once, property TYPE NAME, property list
// CTYPE ITYPE NAME, end_header; other lines are skipped); in ascii, each element item on its own
// line with exactly the numbers its properties make, integers where the type is an integer; in
// binary, every item within the file; list lengths at most kMaxListLength;
// and the face element's vertex_indices (or vertex_index) within the vertex
// count. Content after the last element is ignored, as assimp does.
constexpr uint64_t kMaxListLength = 1 << 16;

struct PlyProperty {
  std::string name, type, count_type;  // count_type: lists only
  bool list = false;
};
struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

bool PlyIntegerType(const std::string& t) {
  return t != "float" && t != "float32" && t != "double" && t != "float64";
}

[[noreturn]] void BadPly(const std::string& path, const std::string& field,
                         const std::string& message) {
  throw BadInput(path, field, message + " (a corrupt PLY file: refused before reading it)");
}

bool ParseNumber(const std::string& t, bool integer, double* out) {
  if (t.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE || !std::isfinite(v)) return false;
  if (integer && v != std::floor(v)) return false;
  *out = v;
  return true;
}

// A value read from the file, for a message: any double (1e104, NaN), which
// a cast to an integer type would make undefined (fuzz_mesh, UBSan: an ascii
// vertex index of 1e104).
std::string NumberText(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

bool IsIndexList(const PlyElement& e, const PlyProperty& p) {
  return e.name == "face" && p.list && (p.name == "vertex_indices" || p.name == "vertex_index");
}

// Reads one binary value of `type` at data[*at] (little or big endian).
bool ReadBinary(const std::string& data, size_t* at, const std::string& type, bool big,
                double* out) {
  const int n = PlyTypeBytes(type);
  if (n == 0 || *at + n > data.size()) return false;
  unsigned char b[8];
  for (int i = 0; i < n; ++i) b[i] = static_cast<unsigned char>(data[*at + (big ? n - 1 - i : i)]);
  *at += n;
  uint64_t u = 0;
  for (int i = n - 1; i >= 0; --i) u = (u << 8) | b[i];
  const std::string& t = type;
  if (t == "char" || t == "int8")
    *out = static_cast<int8_t>(u);
  else if (t == "uchar" || t == "uint8")
    *out = static_cast<uint8_t>(u);
  else if (t == "short" || t == "int16")
    *out = static_cast<int16_t>(u);
  else if (t == "ushort" || t == "uint16")
    *out = static_cast<uint16_t>(u);
  else if (t == "int" || t == "int32")
    *out = static_cast<int32_t>(u);
  else if (t == "uint" || t == "uint32")
    *out = static_cast<uint32_t>(u);
  else if (t == "float" || t == "float32") {
    uint32_t v = static_cast<uint32_t>(u);
    float f;
    std::memcpy(&f, &v, 4);
    *out = f;
  } else {
    double d;
    std::memcpy(&d, &u, 8);
    *out = d;
  }
  return true;
}

void CheckPlyBody(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  const std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  // Header, line by line.
  size_t at = 0;
  int line_no = 0;
  auto next_line = [&](std::string* line) {
    if (at >= data.size()) return false;
    size_t end = data.find('\n', at);
    if (end == std::string::npos) end = data.size();
    *line = data.substr(at, end - at);
    if (!line->empty() && line->back() == '\r') line->pop_back();
    at = end + 1;
    ++line_no;
    return true;
  };
  std::string line, format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (next_line(&line)) {
    const std::string where = "header line " + std::to_string(line_no);
    // A header is lines of text. The words below are split at any C space,
    // assimp's at ' ' and '\t' only, and it ends a line at '\r', '\f' or
    // '\0' too: "end_header\v" is the end to this check, not to assimp,
    // which then read on past its buffer for the next line (fuzz_mesh:
    // SIGSEGV in binary, a hang in ascii). So no control character but tab.
    for (const char c : line)
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t') {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", static_cast<unsigned char>(c));
        BadPly(path, "header", where + ": control character " + hex + " in the header");
      }
    std::istringstream words(line);
    std::string w;
    if (!(words >> w)) continue;  // a blank line
    if (line_no == 1) {
      if (w != "ply") BadPly(path, "header", where + ": expected 'ply'");
    } else if (w == "format") {
      std::string v;
      words >> format >> v;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        BadPly(path, "header", where + ": unknown format '" + ShortValue(format) + "'");
    } else if (w == "comment" || w == "obj_info") {
    } else if (w == "element") {
      PlyElement e;
      std::string n, extra;
      words >> e.name >> n;
      if (e.name.empty() || !ParseCount(n, &e.count) || (words >> extra))
        BadPly(path, "header", where + ": expected 'element NAME COUNT'");
      // assimp sizes its vertex array from the first "vertex" element and
      // fills it from every one: a second wrote past the array (fuzz_mesh,
      // valgrind: 'element vertex 4', then 'element vertex 8').
      for (const PlyElement& other : elements)
        if (other.name == e.name)
          BadPly(path, "header", where + ": element '" + ShortValue(e.name) + "' declared twice");
      elements.push_back(e);
    } else if (w == "property") {
      PlyProperty p;
      std::string extra;
      words >> p.type;
      if (p.type == "list") {
        p.list = true;
        words >> p.count_type >> p.type;
        if (!PlyIntegerType(p.count_type) || PlyTypeBytes(p.count_type) == 0)
          BadPly(path, "header", where + ": a list's count type must be an integer type");
      }
      words >> p.name;
      if (elements.empty() || PlyTypeBytes(p.type) == 0 || p.name.empty() || (words >> extra))
        BadPly(path, "header", where + ": expected 'property TYPE NAME' after an element");
      elements.back().properties.push_back(p);
    } else if (w == "end_header") {
      ended = true;
      break;
    }
    // Any other line is skipped, as assimp skips it (the test model
    // PLY/Wuson.ply has "Created by Blender3D ..." without "comment"); a
    // mangled "property" line so skipped leaves its element's items with
    // more numbers than the header makes, refused below.
  }
  if (!ended || format.empty()) BadPly(path, "header", "no format line or no end_header");
  uint64_t vertices = 0;
  bool has_vertices = false;
  for (const PlyElement& e : elements)
    if (e.name == "vertex") vertices = e.count, has_vertices = true;
  const bool big = format == "binary_big_endian";
  for (const PlyElement& e : elements) {
    for (uint64_t i = 0; i < e.count; ++i) {
      const std::string item = "element " + e.name + " item " + std::to_string(i);
      auto check_index = [&](const PlyElement& el, const PlyProperty& p, double v) {
        if (IsIndexList(el, p) && has_vertices && !(v >= 0 && v < static_cast<double>(vertices)))
          BadPly(path, e.name + " " + std::to_string(i),
                 "vertex index " + ShortValue(NumberText(v)) + " outside the " +
                     std::to_string(vertices) + " vertices");
      };
      if (format == "ascii") {
        do {
          if (!next_line(&line))
            BadPly(path, e.name + " " + std::to_string(i), "the file ends before " + item);
        } while (line.find_first_not_of(" \t") == std::string::npos);
        std::istringstream words(line);
        std::vector<std::string> tokens;
        for (std::string t; words >> t;) tokens.push_back(t);
        size_t k = 0;
        const std::string where = "line " + std::to_string(line_no) + " (" + item + ")";
        for (const PlyProperty& p : e.properties) {
          double v = 0;
          if (p.list) {
            if (k >= tokens.size() || !ParseNumber(tokens[k++], true, &v) || v < 0 ||
                v > kMaxListLength)
              BadPly(path, e.name + " " + std::to_string(i),
                     where + ": expected a list length for " + p.name);
            const uint64_t n = static_cast<uint64_t>(v);
            for (uint64_t j = 0; j < n; ++j) {
              if (k >= tokens.size() || !ParseNumber(tokens[k++], PlyIntegerType(p.type), &v))
                BadPly(path, e.name + " " + std::to_string(i),
                       where + ": expected " + std::to_string(n) + " numbers in " + p.name);
              check_index(e, p, v);
            }
          } else if (k >= tokens.size() || !ParseNumber(tokens[k++], PlyIntegerType(p.type), &v)) {
            BadPly(path, e.name + " " + std::to_string(i),
                   where + ": expected a number (" + p.type + ") for " + p.name);
          }
        }
        if (k != tokens.size())
          BadPly(path, e.name + " " + std::to_string(i),
                 where + ": " + std::to_string(tokens.size()) + " values where the header makes " +
                     std::to_string(k));
      } else {
        for (const PlyProperty& p : e.properties) {
          double v = 0;
          if (p.list) {
            if (!ReadBinary(data, &at, p.count_type, big, &v))
              BadPly(path, e.name + " " + std::to_string(i), "the file ends within " + item);
            if (v < 0 || v > kMaxListLength)
              BadPly(path, e.name + " " + std::to_string(i),
                     "a list length of " + ShortValue(NumberText(v)) + " for " + p.name);
            const uint64_t n = static_cast<uint64_t>(v);
            for (uint64_t j = 0; j < n; ++j) {
              if (!ReadBinary(data, &at, p.type, big, &v))
                BadPly(path, e.name + " " + std::to_string(i), "the file ends within " + item);
              check_index(e, p, v);
            }
          } else if (!ReadBinary(data, &at, p.type, big, &v)) {
            BadPly(path, e.name + " " + std::to_string(i), "the file ends within " + item);
          }
        }
      }
    }
  }
}

}  // namespace

void CheckMeshHeader(const std::string& path) {
  std::error_code ec;
  const uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) return;  // the loader reports it
  std::ifstream f(path, std::ios::binary);
  std::string head(static_cast<size_t>(std::min<uint64_t>(size, kHeaderBytes)), '\0');
  f.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(std::max<std::streamsize>(0, f.gcount())));
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  // assimp takes a file for PLY by its extension or by a "ply" magic in any
  // case ("plY" hung it: fuzz_mesh); CheckPlyBody then wants exactly "ply".
  if (ext == ".ply" || Lower(head.substr(0, 3)) == "ply") {
    CheckPly(path, head, size);
    CheckPlyBody(path);
  } else if (ext == ".off") {
    CheckOff(path, head, size);
    CheckOffAsAssimpReadsIt(path, head, size);
  }
}

}  // namespace occ
