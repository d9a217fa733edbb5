#include "dataset/image_file.h"

#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <system_error>

#include "dataset/layout.h"
#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

namespace {

std::string ReadHead(const fs::path& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput(path.string(), "", "cannot read");
  std::string s(n, '\0');
  in.read(&s[0], static_cast<std::streamsize>(n));
  s.resize(static_cast<size_t>(in.gcount()));
  return s;
}

std::string Stem(int im_id) {
  std::string s = std::to_string(im_id);
  return std::string(s.size() < 6 ? 6 - s.size() : 0, '0') + s;
}

}  // namespace

std::string FindFileIn(const fs::path& scene_dir, const std::string& sub, const std::string& stem,
                       std::initializer_list<const char*> extensions) {
  std::error_code ec;
  for (const char* ext : extensions) {
    const std::string rel = sub + "/" + stem + ext;
    if (fs::is_regular_file(scene_dir / rel, ec)) return rel;
  }
  return "";
}

std::string FindImageFile(const fs::path& scene_dir, int im_id) {
  const std::string stem = Stem(im_id);
  std::string rel = FindFileIn(scene_dir, "rgb", stem, {".png", ".jpg", ".jpeg", ".PNG", ".JPG"});
  if (rel.empty()) rel = FindFileIn(scene_dir, "gray", stem, {".png", ".jpg", ".tif"});
  return rel;
}

std::string FindDepthFile(const fs::path& scene_dir, int im_id) {
  return FindFileIn(scene_dir, "depth", Stem(im_id), {".png", ".tif"});
}

std::pair<int, int> ImageFileSize(const fs::path& path) {
  const std::string file = path.string();
  std::string h = ReadHead(path, 24);
  if (h.size() >= 24 && h.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 &&
      h.compare(12, 4, "IHDR") == 0) {
    auto be32 = [&](size_t p) {
      return (uint32_t(uint8_t(h[p])) << 24) | (uint32_t(uint8_t(h[p + 1])) << 16) |
             (uint32_t(uint8_t(h[p + 2])) << 8) | uint32_t(uint8_t(h[p + 3]));
    };
    const uint32_t w = be32(16), ht = be32(20);
    if (w == 0 || ht == 0 || w > 1000000 || ht > 1000000)
      throw BadInput(file, "IHDR", "implausible image size");
    return {int(w), int(ht)};
  }
  if (h.size() >= 2 && uint8_t(h[0]) == 0xFF && uint8_t(h[1]) == 0xD8) {
    // Markers up to the first SOF (start of frame): its height and width.
    size_t want = 1 << 16;
    for (;;) {
      h = ReadHead(path, want);
      size_t p = 2;
      while (p + 9 <= h.size()) {
        if (uint8_t(h[p]) != 0xFF) break;
        const uint8_t marker = uint8_t(h[p + 1]);
        if (marker == 0xFF) {
          ++p;
          continue;
        }
        const size_t len = (size_t(uint8_t(h[p + 2])) << 8) | uint8_t(h[p + 3]);
        const bool sof =
            marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
        if (sof) {
          const int ht = (uint8_t(h[p + 5]) << 8) | uint8_t(h[p + 6]);
          const int w = (uint8_t(h[p + 7]) << 8) | uint8_t(h[p + 8]);
          if (w == 0 || ht == 0) throw BadInput(file, "SOF", "a JPEG of size 0");
          return {w, ht};
        }
        p += 2 + len;
      }
      if (h.size() < want) break;
      want *= 4;
    }
    throw BadInput(file, "SOF", "a JPEG without a frame header");
  }
  throw BadInput(file, "", "expected a PNG or JPEG image");
}

}  // namespace occ
