#include "renderer/background.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace occ {
namespace render {
namespace {

constexpr float kTwoPi = 6.28318530717958647692f;

uint64_t Mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// A SplitMix64 stream: the pattern's parameters, in a fixed order.
class ParamStream {
 public:
  explicit ParamStream(uint64_t seed) : state_(Mix64(seed ^ 0x6f63636267ULL)) {}
  float Uniform(float lo, float hi) {
    state_ += 0x9e3779b97f4a7c15ULL;
    const double u = (Mix64(state_) >> 11) * (1.0 / 9007199254740992.0);
    return lo + static_cast<float>(u) * (hi - lo);
  }

 private:
  uint64_t state_;
};

// Lattice value in [0, 1) at integer point (x, y).
inline float LatticeValue(int x, int y, uint64_t seed) {
  const uint64_t key =
      (static_cast<uint64_t>(static_cast<uint32_t>(x)) << 32) | static_cast<uint32_t>(y);
  return static_cast<float>(Mix64(key ^ seed) >> 40) * (1.0f / 16777216.0f);
}

// floor() for |x| < 2^31, without a libm call.
inline int FastFloor(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i) ? 1 : 0);
}

inline float Smooth(float t) { return t * t * (3 - 2 * t); }

}  // namespace

BackgroundShader::BackgroundShader(const Background& background, int width, int height,
                                   const LinearImage* image)
    : kind_(background.kind),
      width_(width),
      height_(height),
      color_(background.color),
      color2_(background.color2),
      image_(image) {
  if (kind_ == Background::Kind::kImage && image_ != nullptr) {
    // Cover: the image's scale is the larger of the two ratios.
    const float s = std::max(static_cast<float>(width) / image_->width,
                             static_cast<float>(height) / image_->height);
    scale_ = 1.0f / s;
    half_w_ = 0.5f * width;
    half_h_ = 0.5f * height;
  }
  if (kind_ == Background::Kind::kPattern) {
    // Lengths relative to the image height, so the look does not depend on
    // the resolution.
    ParamStream p(background.pattern_seed);
    const float h = static_cast<float>(std::max(height, 1));
    seed_ = Mix64(background.pattern_seed + 0x9e3779b97f4a7c15ULL);
    inv_cell_ = 1.0f / (h * p.Uniform(0.06f, 0.25f));
    octave_gain_ = p.Uniform(0.2f, 0.6f);
    const float stripe_angle = p.Uniform(0, kTwoPi / 2);
    const float stripe_period = h * p.Uniform(0.03f, 0.2f);
    stripe_kx_ = kTwoPi * std::cos(stripe_angle) / stripe_period;
    stripe_ky_ = kTwoPi * std::sin(stripe_angle) / stripe_period;
    const float check_angle = p.Uniform(0, kTwoPi / 4);
    const float check_size = h * p.Uniform(0.04f, 0.2f);
    check_ax_ = std::cos(check_angle) / check_size;
    check_ay_ = std::sin(check_angle) / check_size;
    check_bx_ = -check_ay_;
    check_by_ = check_ax_;
    w_noise_ = p.Uniform(0.3f, 1.0f);
    w_stripes_ = p.Uniform(0.0f, 0.6f);
    w_checks_ = p.Uniform(0.0f, 0.6f);
    const float sum = w_noise_ + w_stripes_ + w_checks_;
    w_noise_ /= sum;
    w_stripes_ /= sum;
    w_checks_ /= sum;
    // Lattice values over the image (plus a pixel) once per view.
    const float x0 = -1.0f * inv_cell_, x1 = (width + 1.0f) * inv_cell_;
    const float y0 = -1.0f * inv_cell_, y1 = (height + 1.0f) * inv_cell_;
    octaves_[0].Build(seed_, x0, x1, y0, y1);
    octaves_[1].Build(seed_ + 1, 2.1f * x0 + 17.3f, 2.1f * x1 + 17.3f, 2.1f * y0 + 5.7f,
                      2.1f * y1 + 5.7f);
  }
}

void BackgroundShader::Octave::Build(uint64_t s, float x0, float x1, float y0, float y1) {
  seed = s;
  ix0 = FastFloor(x0);
  iy0 = FastFloor(y0);
  nx = FastFloor(x1) - ix0 + 2;
  ny = FastFloor(y1) - iy0 + 2;
  values.resize(static_cast<size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      values[static_cast<size_t>(j) * nx + i] = LatticeValue(ix0 + i, iy0 + j, seed);
}

float BackgroundShader::Octave::Noise(float x, float y) const {
  const int ix = FastFloor(x), iy = FastFloor(y);
  const float tx = Smooth(x - ix), ty = Smooth(y - iy);
  float a, b, c, d;
  const int i = ix - ix0, j = iy - iy0;
  if (i >= 0 && j >= 0 && i + 1 < nx && j + 1 < ny) {
    const float* row = &values[static_cast<size_t>(j) * nx + i];
    a = row[0];
    b = row[1];
    c = row[nx];
    d = row[nx + 1];
  } else {  // outside the precomputed window: the same values, hashed
    a = LatticeValue(ix, iy, seed);
    b = LatticeValue(ix + 1, iy, seed);
    c = LatticeValue(ix, iy + 1, seed);
    d = LatticeValue(ix + 1, iy + 1, seed);
  }
  const float top = a + (b - a) * tx, bottom = c + (d - c) * tx;
  return top + (bottom - top) * ty;
}

float BackgroundShader::Pattern(float u, float v) const {
  const float x = u * inv_cell_, y = v * inv_cell_;
  const float noise = (octaves_[0].Noise(x, y) +
                       octave_gain_ * octaves_[1].Noise(2.1f * x + 17.3f, 2.1f * y + 5.7f)) /
                      (1 + octave_gain_);
  const float stripes = 0.5f + 0.5f * std::sin(stripe_kx_ * u + stripe_ky_ * v);
  const int ca = FastFloor(check_ax_ * u + check_ay_ * v);
  const int cb = FastFloor(check_bx_ * u + check_by_ * v);
  const float checks = ((ca + cb) & 1) != 0 ? 1.0f : 0.0f;
  return std::clamp(w_noise_ * noise + w_stripes_ * stripes + w_checks_ * checks, 0.0f, 1.0f);
}

void BackgroundShader::BuildPixelTable(std::vector<float>* table) const {
  table->resize(static_cast<size_t>(width_) * height_ * 3);
  float* out = table->data();
  tbb::parallel_for(0, height_, [&](int v) {
    for (int u = 0; u < width_; ++u) {
      const Eigen::Vector3f c = Compute(static_cast<float>(u), static_cast<float>(v));
      float* p = out + 3 * (static_cast<size_t>(v) * width_ + u);
      p[0] = c[0];
      p[1] = c[1];
      p[2] = c[2];
    }
  });
}

Eigen::Vector3f BackgroundShader::Compute(float u, float v) const {
  switch (kind_) {
    case Background::Kind::kSolid:
      return color_;
    case Background::Kind::kPattern:
      return color_ + (color2_ - color_) * Pattern(u, v);
    case Background::Kind::kImage:
      if (image_ == nullptr) return color_;
      return image_->SampleClamp((u + 0.5f - half_w_) * scale_ + 0.5f * image_->width,
                                 (v + 0.5f - half_h_) * scale_ + 0.5f * image_->height);
  }
  return color_;
}

}  // namespace render
}  // namespace occ
