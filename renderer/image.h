// Images as the renderer uses them: linear RGB floats, row 0 at the top;
// loading through OpenImageIO and sRGB conversions.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace occ {
namespace render {

struct LinearImage {
  int width = 0, height = 0;
  std::vector<float> rgb;  // width * height * 3, linear RGB

  const float* Texel(int x, int y) const { return &rgb[3 * (static_cast<size_t>(y) * width + x)]; }
  // Bilinear at continuous texel coordinates (texel centres at integer + 0.5),
  // repeating at the borders (textures) or clamping (backgrounds).
  Eigen::Vector3f SampleRepeat(float x, float y) const;
  Eigen::Vector3f SampleClamp(float x, float y) const;
};

// Reads any image OpenImageIO reads (through the module of image_oiio.h); 8- and 16-bit integer
// images are taken as sRGB and linearised, float images as linear. One channel is grey, the fourth
// (alpha) is ignored. Returns false and sets *error when unreadable. A `.tga` file of the kinds
// tga.h decodes is read without the module, to the same floats.
bool LoadLinearImage(const std::string& path, LinearImage* out, std::string* error);
// The module's reading alone (for tests comparing it with tga.h's).
bool LoadLinearImageWithModule(const std::string& path, LinearImage* out, std::string* error);
// Whether LoadLinearImage reads the file without the module (its name and
// header say so; its data may still send it to the module).
bool ReadsWithoutModule(const std::string& path);
// An 8-bit code as a float in [0, 1], as OpenImageIO converts it.
float Uint8ToFloat(uint8_t v);

// Loads the image reader module now (OpenImageIO and its ~250 libraries:
// about 0.5 s of CPU), for a caller that will read images later and can do
// it on another thread meanwhile; LoadLinearImage otherwise loads it on
// first use. Safe to call from any thread, any number of times.
void PreloadImageReader();

// The sRGB transfer function, exact.
float SrgbToLinear(float c);
float LinearToSrgb(float c);

// Linear [0, 1] (clamped; NaN as 0) to 8-bit sRGB, through a 65536-entry
// table (the nearest code except within about 1e-5 of a rounding boundary).
// SrgbTable() is built once, on first use, and never changes.
constexpr int kSrgbTableSize = 65536;
const uint8_t* SrgbTable();
inline uint8_t LinearToSrgb8(const uint8_t* table, float c) {
  // Clamped to [0, 1] (NaN to 0), as maxss then minss: no branches.
  float x = c > 0.0f ? c : 0.0f;
  x = x < 1.0f ? x : 1.0f;
  return table[static_cast<int>(x * (kSrgbTableSize - 1) + 0.5f)];
}
inline uint8_t LinearToSrgb8(float c) { return LinearToSrgb8(SrgbTable(), c); }

}  // namespace render
}  // namespace occ
