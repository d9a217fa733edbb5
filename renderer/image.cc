#include "renderer/image.h"

#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <mutex>

#include "renderer/image_oiio.h"
#include "renderer/tga.h"
#include "util/module.h"

namespace occ {
namespace render {
namespace {

inline Eigen::Vector3f Mix4(const float* a, const float* b, const float* c, const float* d,
                            float fx, float fy) {
  Eigen::Vector3f out;
  for (int k = 0; k < 3; ++k) {
    const float top = a[k] + (b[k] - a[k]) * fx;
    const float bottom = c[k] + (d[k] - c[k]) * fx;
    out[k] = top + (bottom - top) * fy;
  }
  return out;
}

}  // namespace

const uint8_t* SrgbTable() {
  static const std::array<uint8_t, kSrgbTableSize> table = [] {
    std::array<uint8_t, kSrgbTableSize> t{};
    for (int i = 0; i < kSrgbTableSize; ++i) {
      const float s = LinearToSrgb(static_cast<float>(i) / (kSrgbTableSize - 1));
      t[i] = static_cast<uint8_t>(std::lround(std::clamp(s, 0.0f, 1.0f) * 255));
    }
    return t;
  }();
  return table.data();
}

Eigen::Vector3f LinearImage::SampleRepeat(float x, float y) const {
  // Reduce to one period, [0, size] (the end included by rounding), so that
  // the texel left of x - 0.5 is in [-1, size - 1]: no integer modulo.
  if (!std::isfinite(x)) x = 0.0f;
  if (!std::isfinite(y)) y = 0.0f;
  x -= width * std::floor(x * (1.0f / width));
  y -= height * std::floor(y * (1.0f / height));
  const float fx0 = std::floor(x - 0.5f), fy0 = std::floor(y - 0.5f);
  int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
  if (x0 < 0) x0 += width;
  if (x0 >= width) x0 -= width;
  if (y0 < 0) y0 += height;
  if (y0 >= height) y0 -= height;
  const int x1 = x0 + 1 == width ? 0 : x0 + 1;
  const int y1 = y0 + 1 == height ? 0 : y0 + 1;
  return Mix4(Texel(x0, y0), Texel(x1, y0), Texel(x0, y1), Texel(x1, y1), x - 0.5f - fx0,
              y - 0.5f - fy0);
}

Eigen::Vector3f LinearImage::SampleClamp(float x, float y) const {
  if (!std::isfinite(x)) x = 0.0f;
  if (!std::isfinite(y)) y = 0.0f;
  const float cx = std::clamp(x - 0.5f, 0.0f, static_cast<float>(width - 1));
  const float cy = std::clamp(y - 0.5f, 0.0f, static_cast<float>(height - 1));
  const int x0 = static_cast<int>(cx), y0 = static_cast<int>(cy);
  const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
  return Mix4(Texel(x0, y0), Texel(x1, y0), Texel(x0, y1), Texel(x1, y1), cx - x0, cy - y0);
}

namespace {

// The OpenImageIO module, loaded once (see image_oiio.h).
struct OiioModule {
  decltype(&occ_oiio_read) read = nullptr;
  decltype(&occ_oiio_free) free = nullptr;
  std::string error;
};

const OiioModule& Oiio() {
  static const OiioModule module = [] {
    OiioModule m;
    std::string error;
    void* handle = OpenModule(OCC_IMAGE_OIIO_FILE, OCC_IMAGE_OIIO_MODULE, &error);
    if (!handle) {
      m.error = "cannot load the image reader: " + error;
      return m;
    }
    m.read = reinterpret_cast<decltype(&occ_oiio_read)>(dlsym(handle, "occ_oiio_read"));
    m.free = reinterpret_cast<decltype(&occ_oiio_free)>(dlsym(handle, "occ_oiio_free"));
    if (!m.read || !m.free) {
      m.read = nullptr;
      m.error = std::string("the image reader ") + OCC_IMAGE_OIIO_FILE +
                " lacks occ_oiio_read/occ_oiio_free";
    }
    return m;  // the handle stays open for the life of the process
  }();
  return module;
}

}  // namespace

void PreloadImageReader() { Oiio(); }

namespace {

// Pixels as a reader gives them to ToLinear: floats, nch channels.
void ToLinear(const float* pixels, int w, int h, int nch, bool is_float, LinearImage* out) {
  out->width = w;
  out->height = h;
  out->rgb.resize(static_cast<size_t>(w) * h * 3);
  for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i) {
    for (int k = 0; k < 3; ++k) {
      const float c = pixels[i * nch + std::min(k, nch >= 3 ? 2 : 0)];
      out->rgb[3 * i + k] = is_float ? std::max(c, 0.0f) : SrgbToLinear(c);
    }
  }
}

bool HasTgaExtension(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".tga";
}

// The TGA kinds of tga.h, read without the module; false for any other
// file (and one that cannot be read), which the module then reads.
bool LoadTga(const std::string& path, LinearImage* out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)),
                                   std::istreambuf_iterator<char>());
  if (f.bad()) return false;
  Image8 im;
  if (!DecodeTga(bytes.data(), bytes.size(), &im)) return false;
  // Each 8-bit code as ToLinear takes the module's float for it (code /
  // 255 as OpenImageIO converts it): the same values, from a table of 256.
  std::array<float, 256> linear;
  for (int v = 0; v < 256; ++v) linear[v] = SrgbToLinear(Uint8ToFloat(static_cast<uint8_t>(v)));
  out->width = im.width;
  out->height = im.height;
  const size_t n = static_cast<size_t>(im.width) * im.height;
  out->rgb.resize(3 * n);
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      out->rgb[3 * i + k] = linear[im.data[i * im.channels + (im.channels == 3 ? k : 0)]];
  return true;
}

}  // namespace

float Uint8ToFloat(uint8_t v) { return static_cast<float>(v) * (1.0f / 255.0f); }

bool LoadLinearImageWithModule(const std::string& path, LinearImage* out, std::string* error) {
  const OiioModule& oiio = Oiio();
  if (!oiio.read) {
    *error = oiio.error;
    return false;
  }
  int w = 0, h = 0, nch = 0, is_float = 0;
  float* pixels = nullptr;
  char message[512] = {0};
  if (!oiio.read(path.c_str(), &w, &h, &nch, &is_float, &pixels, message, sizeof message)) {
    *error = message[0] ? message : "OpenImageIO cannot read it";
    return false;
  }
  ToLinear(pixels, w, h, nch, is_float != 0, out);
  oiio.free(pixels);
  return true;
}

bool LoadLinearImage(const std::string& path, LinearImage* out, std::string* error) {
  if (HasTgaExtension(path) && LoadTga(path, out)) return true;
  return LoadLinearImageWithModule(path, out, error);
}

bool ReadsWithoutModule(const std::string& path) {
  if (!HasTgaExtension(path)) return false;
  std::ifstream f(path, std::ios::binary);
  uint8_t header[kTgaHeader] = {0};
  if (!f.read(reinterpret_cast<char*>(header), sizeof header)) return false;
  // The header decides: a file of a kind tga.h takes whose data turns out
  // damaged still goes to the module, on first use.
  return TgaHeaderIsDecodable(header);
}

float SrgbToLinear(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

float LinearToSrgb(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

}  // namespace render
}  // namespace occ
