#include "scenes/mesh_precheck.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "geometry/error.h"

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
// edge counts; '#' starts a comment.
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
  if (magic.size() < 3 || magic.compare(magic.size() - 3, 3, "off") != 0) return;
  size_t k = 1;
  const std::string prefix = tokens[0].substr(0, tokens[0].size() - 3);
  if (prefix.find('n') != std::string::npos) ++k;  // nOFF: the dimension first
  uint64_t nv = 0, nf = 0;
  if (tokens.size() < k + 2 || !ParseCount(tokens[k], &nv) || !ParseCount(tokens[k + 1], &nf))
    return;
  const uint64_t need = std::min(kHuge, Times(nv, 6) + Times(nf, 2));
  if (TooMany(need, size, consumed))
    Refuse(path, std::to_string(nv) + " vertices and " + std::to_string(nf) + " faces", need, size);
}

int PlyTypeBytes(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" ||
      t == "float32")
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
  if (head.compare(0, 3, "ply") == 0) {
    CheckPly(path, head, size);
  } else if (ext == ".off") {
    CheckOff(path, head, size);
  }
}

}  // namespace occ
