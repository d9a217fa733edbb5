// PNG writing throughput: libpng's defaults (zlib level 6, adaptive filter)
// against occbench's choice (zlib level 1, "Up" filter), on 640x480 frames:
// a synthetic rendered view (shaded objects over a patterned background,
// clean and with sensor-like noise), a photograph (an assimp test texture),
// a depth map and a mask.
// Run: build/tests/dataset/dataset_png_benchmark [photo.jpg]
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "dataset/png_io.h"

namespace {

constexpr int kW = 640, kH = 480;

occ::ImageRgb8 SyntheticRender(float noise_sigma) {
  occ::ImageRgb8 im{kW, kH, std::vector<uint8_t>(3 * kW * kH)};
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0, 1);
  struct Blob {
    float cx, cy, r;
    float col[3];
  };
  const Blob blobs[] = {{220, 250, 110, {0.9f, 0.8f, 0.1f}},
                        {380, 230, 90, {0.8f, 0.3f, 0.2f}},
                        {300, 330, 70, {0.2f, 0.6f, 0.3f}},
                        {470, 330, 60, {0.3f, 0.3f, 0.8f}}};
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      float c[3];
      const bool check = ((x / 40) + (y / 40)) % 2 == 0;
      for (int k = 0; k < 3; ++k) c[k] = (check ? 0.55f : 0.45f) - 0.2f * y / kH;
      for (const Blob& b : blobs) {
        const float dx = (x - b.cx) / b.r, dy = (y - b.cy) / b.r;
        const float d2 = dx * dx + dy * dy;
        if (d2 < 1) {
          const float nz = std::sqrt(1 - d2);
          const float shade =
              0.25f + 0.75f * std::max(0.f, 0.5f * nz - 0.4f * dx - 0.3f * dy + 0.3f);
          for (int k = 0; k < 3; ++k) c[k] = b.col[k] * shade;
        }
      }
      for (int k = 0; k < 3; ++k) {
        const float v = 255 * c[k] + noise_sigma * noise(rng);
        im.data[3 * (y * kW + x) + k] = static_cast<uint8_t>(std::clamp(v, 0.f, 255.f));
      }
    }
  }
  return im;
}

bool Photo(const std::string& path, occ::ImageRgb8* out) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return false;
  const OIIO::ImageSpec spec = in->spec();
  std::vector<uint8_t> px(static_cast<size_t>(spec.width) * spec.height * 3);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data())) return false;
  *out = occ::ImageRgb8{kW, kH, std::vector<uint8_t>(3 * kW * kH)};
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const int sx = x * spec.width / kW, sy = y * spec.height / kH;
      for (int k = 0; k < 3; ++k) {
        out->data[3 * (y * kW + x) + k] = px[3 * (sy * spec.width + sx) + k];
      }
    }
  }
  return true;
}

occ::ImageGray16 Depth() {
  std::vector<float> mm(kW * kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const float dx = (x - 320) / 150.f, dy = (y - 260) / 150.f;
      const float d2 = dx * dx + dy * dy;
      mm[y * kW + x] = d2 < 1 ? 600 - 80 * std::sqrt(1 - d2) : (y > 300 ? 700 + (480 - y) : 0);
    }
  }
  return occ::QuantiseDepth(kW, kH, mm.data(), occ::kDefaultDepthScale);
}

occ::ImageGray8 Mask() {
  std::vector<uint8_t> m(kW * kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const float dx = (x - 300) / 120.f, dy = (y - 250) / 90.f;
      m[y * kW + x] = dx * dx + dy * dy < 1 && !(x > 330 && y < 240);
    }
  }
  return occ::MaskImage(kW, kH, m.data());
}

template <typename Image>
void Measure(const char* name, const Image& im) {
  const occ::PngOptions configs[2] = {{-1, false}, {1, true}};
  const char* labels[2] = {"default (zlib 6, adaptive)", "zlib 1 + Up"};
  for (int c = 0; c < 2; ++c) {
    std::vector<double> ms;
    size_t bytes = 0;
    for (int rep = 0; rep < 15; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      bytes = occ::EncodePng(im, configs[c]).size();
      const auto t1 = std::chrono::steady_clock::now();
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    std::printf("%-22s %-28s %8.2f ms  %9zu bytes\n", name, labels[c], ms[ms.size() / 2], bytes);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string photo_path =
      argc > 1 ? argv[1]
               : std::string(OCC_MODELS_DIR) + "/LWO/LWO2/MappingModes/earthSpherical.jpg";
  std::printf("640x480, median of 15 encodes, one thread\n");
  Measure("rgb render, clean", SyntheticRender(0));
  Measure("rgb render, noise 1.5", SyntheticRender(1.5f));
  occ::ImageRgb8 photo;
  if (Photo(photo_path, &photo)) {
    Measure("rgb photo", photo);
  } else {
    std::printf("(no photo at %s)\n", photo_path.c_str());
  }
  Measure("depth 16-bit", Depth());
  Measure("mask 8-bit", Mask());
  return 0;
}
