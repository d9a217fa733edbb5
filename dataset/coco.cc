#include "dataset/coco.h"

#include <algorithm>

#include "util/error.h"

namespace occ {

Rle EncodeRle(const uint8_t* mask, int height, int width) {
  Rle rle{height, width, {}};
  uint8_t previous = 0;
  uint32_t run = 0;
  for (int x = 0; x < width; ++x) {
    for (int y = 0; y < height; ++y) {
      const uint8_t v = mask[static_cast<size_t>(y) * width + x] ? 1 : 0;
      if (v != previous) {
        rle.counts.push_back(run);
        run = 0;
        previous = v;
      }
      ++run;
    }
  }
  rle.counts.push_back(run);
  return rle;
}

std::vector<uint8_t> DecodeRle(const Rle& rle) {
  const size_t n = static_cast<size_t>(rle.height) * rle.width;
  std::vector<uint8_t> mask(n, 0);
  size_t j = 0;  // column-major position
  uint8_t v = 0;
  for (uint32_t c : rle.counts) {
    if (c > n - j) throw Failure("RLE counts exceed the mask size");
    for (uint32_t k = 0; k < c; ++k, ++j) {
      if (v) {
        const size_t x = j / rle.height, y = j % rle.height;
        mask[y * rle.width + x] = 1;
      }
    }
    v = 1 - v;
  }
  if (j != n) throw Failure("RLE counts do not cover the mask");
  return mask;
}

std::string RleCountsToString(const std::vector<uint32_t>& counts) {
  std::string s;
  for (size_t i = 0; i < counts.size(); ++i) {
    int64_t x = counts[i];
    if (i > 2) x -= counts[i - 2];
    bool more = true;
    while (more) {
      char c = static_cast<char>(x & 0x1f);
      x >>= 5;  // arithmetic shift: negative values stay negative
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      s.push_back(static_cast<char>(c + 48));
    }
  }
  return s;
}

std::vector<uint32_t> RleCountsFromString(const std::string& s, const std::string& file,
                                          const std::string& field) {
  std::vector<uint32_t> counts;
  size_t p = 0;
  while (p < s.size()) {
    int64_t x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= s.size() || k > 6) {
        throw BadInput(file, field, "expected a COCO compressed RLE string");
      }
      const int c = static_cast<unsigned char>(s[p]) - 48;
      if (c < 0 || c > 63) {
        throw BadInput(file, field,
                       "expected a COCO compressed RLE string (characters "
                       "'0'..'o')");
      }
      x |= static_cast<int64_t>(c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p;
      ++k;
      if (!more && (c & 0x10)) x |= -(int64_t{1} << (5 * k));  // sign-extend
    }
    if (counts.size() > 2) x += counts[counts.size() - 2];
    if (x < 0 || x > int64_t{0xffffffff}) {
      throw BadInput(file, field, "RLE string decodes to a negative count");
    }
    counts.push_back(static_cast<uint32_t>(x));
  }
  return counts;
}

std::array<int, 4> CocoMaskBox(const uint8_t* mask, int height, int width) {
  int x0 = width, y0 = height, x1 = -1, y1 = -1;
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = mask + static_cast<size_t>(y) * width;
    for (int x = 0; x < width; ++x) {
      if (!row[x]) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = y;
    }
  }
  if (x1 < 0) return {0, 0, 0, 0};
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

int64_t RleArea(const Rle& rle) {
  int64_t area = 0;
  for (size_t i = 1; i < rle.counts.size(); i += 2) area += rle.counts[i];
  return area;
}

int64_t CocoImageId(int scene_id, int im_id) { return int64_t{scene_id} * 1000000 + im_id; }

Json BuildCocoInstances(const std::vector<CocoImage>& images,
                        const std::vector<CocoAnnotation>& annotations,
                        const std::vector<CocoCategory>& categories, const Json& info) {
  const JsonOut out("instances.json");
  Json root;
  root["info"] = info;
  Json& jimages = root["images"] = Json::array();
  for (const CocoImage& im : images) {
    Json j;
    j["id"] = im.id;
    j["file_name"] = im.file_name;
    j["width"] = im.width;
    j["height"] = im.height;
    j["scene_id"] = im.scene_id;
    j["im_id"] = im.im_id;
    jimages.push_back(std::move(j));
  }
  Json& jannotations = root["annotations"] = Json::array();
  for (size_t i = 0; i < annotations.size(); ++i) {
    const CocoAnnotation& a = annotations[i];
    const std::string field = "annotations[" + std::to_string(i) + "]";
    Json j;
    j["id"] = a.id;
    j["image_id"] = a.image_id;
    j["category_id"] = a.category_id;
    j["segmentation"] = {{"size", {a.segmentation.height, a.segmentation.width}},
                         {"counts", RleCountsToString(a.segmentation.counts)}};
    j["area"] = RleArea(a.segmentation);
    j["bbox"] = a.bbox;
    j["bbox_obj"] = a.bbox_obj;
    j["iscrowd"] = 0;
    j["ignore"] = a.ignore ? 1 : 0;
    if (a.ellipse) {
      const Ellipse& e = *a.ellipse;
      if (!IsCanonical(e)) out.Fail(field + ".ellipse", "not canonical");
      j["ellipse"] = {e.cx, e.cy, e.a, e.b, e.theta};
    } else {
      j["ellipse"] = nullptr;
    }
    j["visib_fract"] = out.Number(a.visib_fract, field + ".visib_fract");
    j["inst_id"] = a.inst_id;
    jannotations.push_back(std::move(j));
  }
  Json& jcategories = root["categories"] = Json::array();
  for (const CocoCategory& c : categories) {
    jcategories.push_back({{"id", c.id}, {"name", c.name}, {"supercategory", c.supercategory}});
  }
  return root;
}

}  // namespace occ
