// PNG writing and reading throughput (issue 17): occbench's writer
// (libdeflate level 1, a fixed filter per kind, masks by png_io's
// run-length deflate) against libpng + zlib (adaptive filters) at zlib's
// level 6 (libpng's default) and level 1 (Z_RLE for masks), each file then
// read by png_io (libdeflate) and by libpng (the same file with a tEXt
// chunk, which png_io leaves to libpng). On 640x480 frames: a synthetic
// rendered view (clean and with sensor-like noise), a photograph (an assimp
// test texture), a depth map and a mask; or a generated scene's own frames:
// Run: build/tests/dataset/dataset_png_benchmark [photo.jpg]
//      build/tests/dataset/dataset_png_benchmark --scene DATASET/test/000000
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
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

double MedianMs(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

template <typename F>
double TimeMs(int reps, F&& f) {
  std::vector<double> ms;
  for (int rep = 0; rep < reps; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  return MedianMs(ms);
}

occ::ImageRgb8 Decode(const std::string& b, const occ::ImageRgb8*) {
  return occ::DecodePngRgb8(b, "bench.png");
}
occ::ImageGray8 Decode(const std::string& b, const occ::ImageGray8*) {
  return occ::DecodePngGray8(b, "bench.png");
}
occ::ImageGray16 Decode(const std::string& b, const occ::ImageGray16*) {
  return occ::DecodePngGray16(b, "bench.png");
}

// The file with a tEXt chunk after IHDR (CRC included): png_io reads it
// through libpng.
std::string WithTextChunk(const std::string& png) {
  static const char kChunk[] = "\x00\x00\x00\x03tEXtC\x00x";  // "C", 0, "x"
  std::string chunk(kChunk, 11);
  // CRC-32 of type and data, bitwise (the benchmark's own, not png_io's).
  uint32_t crc = 0xffffffffu;
  for (size_t i = 4; i < chunk.size(); ++i) {
    crc ^= static_cast<uint8_t>(chunk[i]);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  crc ^= 0xffffffffu;
  for (int k = 3; k >= 0; --k) chunk.push_back(static_cast<char>(crc >> (8 * k)));
  std::string out = png;
  out.insert(33, chunk);
  return out;
}

// Writing: median of 15 encodes; reading: median of 15 decodes of that file
// by png_io and by libpng. The images of a kind are timed one after another
// and the times summed (a scene's 20 masks: the time of all 20).
template <typename Image>
void Measure(const char* name, const std::vector<Image>& images, bool mask) {
  struct Writer {
    const char* label;
    occ::PngOptions options;
  };
  const Writer writers[3] = {{"libpng + zlib 6, adaptive", {-1, false, false}},
                             {"libpng + zlib 1, adaptive", {1, false, mask}},
                             {"occbench (libdeflate 1)", {1, true, mask}}};
  for (const Writer& w : writers) {
    double encode = 0, read_ours = 0, read_libpng = 0;
    size_t bytes = 0;
    for (const Image& im : images) {
      std::string file;
      encode += TimeMs(15, [&] { file = occ::EncodePng(im, w.options); });
      bytes += file.size();
      const std::string text = WithTextChunk(file);
      read_ours += TimeMs(15, [&] { Decode(file, &im); });
      read_libpng += TimeMs(15, [&] { Decode(text, &im); });
      if (Decode(file, &im).data != im.data || Decode(text, &im).data != im.data) {
        std::printf("round trip failed: %s %s\n", name, w.label);
      }
    }
    std::printf("%-22s %-27s write %8.3f ms %10zu bytes | read %7.3f ms, by libpng %7.3f ms\n",
                name, w.label, encode, bytes, read_ours, read_libpng);
  }
}

template <typename Image>
void Measure(const char* name, const Image& im, bool mask = false) {
  Measure(name, std::vector<Image>{im}, mask);
}

// A generated scene's frames: the first 4 RGB and depth images and the
// masks of the first 2 views.
int MeasureScene(const std::filesystem::path& scene) {
  namespace fs = std::filesystem;
  std::vector<fs::path> rgb, depth, mask, visib;
  for (const char* sub : {"rgb", "depth", "mask", "mask_visib"}) {
    if (!fs::is_directory(scene / sub)) {
      std::printf("no %s/ under %s\n", sub, scene.c_str());
      return 1;
    }
  }
  for (const auto& e : fs::directory_iterator(scene / "rgb")) rgb.push_back(e.path());
  for (const auto& e : fs::directory_iterator(scene / "depth")) depth.push_back(e.path());
  for (const auto& e : fs::directory_iterator(scene / "mask")) mask.push_back(e.path());
  for (const auto& e : fs::directory_iterator(scene / "mask_visib")) visib.push_back(e.path());
  for (auto* v : {&rgb, &depth, &mask, &visib}) std::sort(v->begin(), v->end());
  std::vector<occ::ImageRgb8> rgbs;
  std::vector<occ::ImageGray16> depths;
  std::vector<occ::ImageGray8> masks, visibs;
  for (size_t i = 0; i < std::min<size_t>(4, rgb.size()); ++i) {
    rgbs.push_back(occ::ReadPngRgb8(rgb[i]));
    depths.push_back(occ::ReadPngGray16(depth[i]));
  }
  // Mask files are named VIEW_INSTANCE: those of the first two views.
  const std::string second = rgb.size() > 1 ? rgb[1].stem().string() : "";
  for (const auto& [files, out] : {std::pair{&mask, &masks}, std::pair{&visib, &visibs}}) {
    for (const fs::path& p : *files) {
      const std::string view = p.stem().string().substr(0, 6);
      if (view == rgb[0].stem().string() || view == second) out->push_back(occ::ReadPngGray8(p));
    }
  }
  std::printf("%s: %zu RGB, %zu depth, %zu + %zu masks (times and sizes summed per kind)\n",
              scene.c_str(), rgbs.size(), depths.size(), masks.size(), visibs.size());
  Measure("rgb", rgbs, false);
  Measure("depth", depths, false);
  Measure("mask", masks, true);
  Measure("mask_visib", visibs, true);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 2 && std::string(argv[1]) == "--scene") return MeasureScene(argv[2]);
  const std::string photo_path =
      argc > 1 ? argv[1]
               : std::string(OCC_MODELS_DIR) + "/LWO/LWO2/MappingModes/earthSpherical.jpg";
  std::printf("640x480, median of 15 encodes and decodes, one thread\n");
  Measure("rgb render, clean", SyntheticRender(0));
  Measure("rgb render, noise 1.5", SyntheticRender(1.5f));
  occ::ImageRgb8 photo;
  if (Photo(photo_path, &photo)) {
    Measure("rgb photo", photo);
  } else {
    std::printf("(no photo at %s)\n", photo_path.c_str());
  }
  Measure("depth 16-bit", Depth());
  Measure("mask 8-bit", Mask(), true);
  return 0;
}
