// What a ray that hits nothing sees: a solid colour, a procedural pattern
// (a pure function of the pixel position and Background::pattern_seed) or an
// image scaled to cover the view.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "renderer/image.h"
#include "renderer/renderer.h"

namespace occ {
namespace render {

class BackgroundShader {
 public:
  // image: the loaded Background::image_path for kImage (else unused).
  BackgroundShader(const Background& background, int width, int height, const LinearImage* image);

  // Linear RGB at continuous pixel position (u, v) (centres at integers).
  // Inline for the pixel table's lookups (most lanes of a frame's packets).
  Eigen::Vector3f At(float u, float v) const {
    if (table_ != nullptr) {
      const int iu = static_cast<int>(u), iv = static_cast<int>(v);
      if (static_cast<float>(iu) == u && static_cast<float>(iv) == v && iu >= 0 && iv >= 0 &&
          iu < width_ && iv < height_) {
        const float* p = table_ + 3 * (static_cast<size_t>(iv) * width_ + iu);
        return {p[0], p[1], p[2]};
      }
    }
    return Compute(u, v);
  }

  // For a background seen in many views of one size (a static scene): the
  // colours At() gives at every pixel centre, width * height * 3 floats,
  // row-major. Built once and handed to the shader of each later view with
  // UsePixelTable, At(u, v) at a pixel centre then reads the same values
  // instead of computing them (sub-pixel samples still compute).
  void BuildPixelTable(std::vector<float>* table) const;
  void UsePixelTable(const float* table) { table_ = table; }

 private:
  Eigen::Vector3f Compute(float u, float v) const;  // At() without the table
  float Pattern(float u, float v) const;            // mixing weight in [0, 1]

  // One octave of value noise: hashed lattice values, precomputed over the
  // view's window (outside it they are hashed on the fly, the same values).
  struct Octave {
    uint64_t seed = 0;
    int ix0 = 0, iy0 = 0, nx = 0, ny = 0;
    std::vector<float> values;
    void Build(uint64_t s, float x0, float x1, float y0, float y1);
    float Noise(float x, float y) const;
  };

  Background::Kind kind_;
  int width_ = 0, height_ = 0;
  const float* table_ = nullptr;
  Eigen::Vector3f color_, color2_;
  const LinearImage* image_ = nullptr;
  // kImage: texel = (u + 0.5 - width / 2) * scale_ + image size / 2.
  float half_w_ = 0, half_h_ = 0, scale_ = 1;
  // kPattern: parameters drawn from the seed.
  uint64_t seed_ = 0;
  float inv_cell_ = 1, octave_gain_ = 0.5f;
  float stripe_kx_ = 0, stripe_ky_ = 0;
  float check_ax_ = 0, check_ay_ = 0, check_bx_ = 0, check_by_ = 0;
  float w_noise_ = 1, w_stripes_ = 0, w_checks_ = 0;
  Octave octaves_[2];
};

}  // namespace render
}  // namespace occ
