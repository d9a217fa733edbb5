// renderer/tga.h: TGA textures read without OpenImageIO. Files of every kind
// it takes are written here from known pixels (raw and run-length data
// written by this test's own encoder, rows bottom-up and top-down) and read
// back twice: through LoadLinearImage (tga.h) and through the OpenImageIO
// module alone, which must give the same floats bit for bit, so rendered
// bytes do not change. Other kinds and damaged files are left to the module.
#include "renderer/tga.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "renderer/image.h"
#include "tests/common/temp_folder.h"

namespace occ::render {
namespace {

using test::TempFolder;

struct Source {
  int width = 0, height = 0, channels = 3;
  std::vector<uint8_t> rgb;  // row 0 at the top, RGB or grey
};

// Every 8-bit code in every channel, then random pixels with repeats (so
// that run-length packets of both kinds occur, some across rows).
Source Pattern(int width, int height, int channels, uint32_t seed) {
  Source s{width, height, channels, {}};
  std::mt19937 rng(seed);
  s.rgb.resize(static_cast<size_t>(width) * height * channels);
  for (size_t i = 0; i < s.rgb.size(); ++i) {
    const size_t pixel = i / channels;
    if (pixel < 256) {
      s.rgb[i] = static_cast<uint8_t>((pixel + 85 * (i % channels)) & 255);
    } else if (pixel % 7 < 3 && pixel > 256) {
      s.rgb[i] = s.rgb[i - channels];  // repeats of the pixel before
    } else {
      s.rgb[i] = static_cast<uint8_t>(rng() & 255);
    }
  }
  return s;
}

// A TGA file of `s`: type 2/3 (raw) or 10/11 (run-length), pixels in file
// order (BGR), `top_down` setting descriptor bit 5, an image ID of id bytes.
std::vector<uint8_t> EncodeTga(const Source& s, bool rle, bool top_down, int id = 0) {
  const bool grey = s.channels == 1;
  std::vector<uint8_t> f(18, 0);
  f[0] = static_cast<uint8_t>(id);
  f[2] = static_cast<uint8_t>(grey ? (rle ? 11 : 3) : (rle ? 10 : 2));
  f[12] = static_cast<uint8_t>(s.width & 255);
  f[13] = static_cast<uint8_t>(s.width >> 8);
  f[14] = static_cast<uint8_t>(s.height & 255);
  f[15] = static_cast<uint8_t>(s.height >> 8);
  f[16] = static_cast<uint8_t>(grey ? 8 : 24);
  f[17] = top_down ? 0x20 : 0;
  for (int i = 0; i < id; ++i) f.push_back(static_cast<uint8_t>('a' + i));
  // Pixels in file order.
  std::vector<std::vector<uint8_t>> px;
  for (int r = 0; r < s.height; ++r) {
    const int y = top_down ? r : s.height - 1 - r;
    for (int x = 0; x < s.width; ++x) {
      const uint8_t* p = &s.rgb[(static_cast<size_t>(y) * s.width + x) * s.channels];
      px.push_back(grey ? std::vector<uint8_t>{p[0]} : std::vector<uint8_t>{p[2], p[1], p[0]});
    }
  }
  if (!rle) {
    for (const auto& p : px) f.insert(f.end(), p.begin(), p.end());
    return f;
  }
  size_t i = 0;
  while (i < px.size()) {
    size_t run = 1;
    while (i + run < px.size() && run < 128 && px[i + run] == px[i]) ++run;
    if (run >= 2) {
      f.push_back(static_cast<uint8_t>(0x80 | (run - 1)));
      f.insert(f.end(), px[i].begin(), px[i].end());
      i += run;
      continue;
    }
    size_t raw = 1;
    while (i + raw < px.size() && raw < 128 &&
           !(i + raw + 1 < px.size() && px[i + raw + 1] == px[i + raw]))
      ++raw;
    f.push_back(static_cast<uint8_t>(raw - 1));
    for (size_t k = 0; k < raw; ++k) f.insert(f.end(), px[i + k].begin(), px[i + k].end());
    i += raw;
  }
  return f;
}

void WriteFile(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

bool SameFloats(const LinearImage& a, const LinearImage& b) {
  return a.width == b.width && a.height == b.height && a.rgb.size() == b.rgb.size() &&
         std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)) == 0;
}

TEST(Tga, DecodesEveryKindItTakesToTheSourcePixels) {
  for (const int channels : {3, 1}) {
    for (const bool rle : {false, true}) {
      for (const bool top_down : {false, true}) {
        const Source s = Pattern(37, 11, channels, 7);
        const std::vector<uint8_t> file = EncodeTga(s, rle, top_down, 5);
        Image8 im;
        ASSERT_TRUE(DecodeTga(file.data(), file.size(), &im))
            << channels << " " << rle << " " << top_down;
        EXPECT_EQ(im.width, s.width);
        EXPECT_EQ(im.height, s.height);
        EXPECT_EQ(im.channels, channels);
        EXPECT_EQ(im.data, s.rgb) << channels << " " << rle << " " << top_down;
      }
    }
  }
}

TEST(Tga, GivesTheSameFloatsAsOpenImageIo) {
  TempFolder tmp("occ_tga");
  int files = 0;
  for (const int channels : {3, 1}) {
    for (const bool rle : {false, true}) {
      for (const bool top_down : {false, true}) {
        const Source s = Pattern(40, 9, channels, 11);
        const std::string path = (tmp.path() / ("t" + std::to_string(files++) + ".tga")).string();
        WriteFile(path, EncodeTga(s, rle, top_down));
        ASSERT_TRUE(ReadsWithoutModule(path)) << path;
        LinearImage ours, theirs;
        std::string error;
        ASSERT_TRUE(LoadLinearImage(path, &ours, &error)) << error;
        ASSERT_TRUE(LoadLinearImageWithModule(path, &theirs, &error)) << error;
        EXPECT_TRUE(SameFloats(ours, theirs)) << path;
      }
    }
  }
  // The bundled duck's texture, and another of the assimp test models.
  for (const std::string name : {"Collada/duckCM.tga", "X/top.tga"}) {
    const std::string path = std::string(OCC_MODELS_DIR) + "/" + name;
    ASSERT_TRUE(ReadsWithoutModule(path)) << path;
    LinearImage ours, theirs;
    std::string error;
    ASSERT_TRUE(LoadLinearImage(path, &ours, &error)) << error;
    ASSERT_TRUE(LoadLinearImageWithModule(path, &theirs, &error)) << error;
    EXPECT_GT(ours.width, 0);
    EXPECT_TRUE(SameFloats(ours, theirs)) << path;
  }
}

TEST(Tga, CodesBecomeOpenImageIosFloats) {
  // Each 8-bit code through the module (a grey file of all 256 codes).
  TempFolder tmp("occ_tga");
  Source s{256, 1, 1, {}};
  for (int v = 0; v < 256; ++v) s.rgb.push_back(static_cast<uint8_t>(v));
  const std::string path = (tmp.path() / "codes.tga").string();
  WriteFile(path, EncodeTga(s, false, true));
  LinearImage theirs;
  std::string error;
  ASSERT_TRUE(LoadLinearImageWithModule(path, &theirs, &error)) << error;
  for (int v = 0; v < 256; ++v) {
    const float mine = SrgbToLinear(Uint8ToFloat(static_cast<uint8_t>(v)));
    EXPECT_EQ(std::memcmp(&mine, &theirs.rgb[3 * v], sizeof(float)), 0) << v;
    EXPECT_EQ(theirs.rgb[3 * v], theirs.rgb[3 * v + 2]);  // grey to all three
  }
  EXPECT_EQ(Uint8ToFloat(0), 0.0f);
  EXPECT_EQ(Uint8ToFloat(255), 1.0f);
}

TEST(Tga, OtherKindsAndDamagedFilesGoToTheModule) {
  const Source s = Pattern(20, 6, 3, 3);
  const std::vector<uint8_t> good = EncodeTga(s, false, false);
  const std::vector<uint8_t> good_rle = EncodeTga(s, true, false);
  Image8 im;
  ASSERT_TRUE(DecodeTga(good.data(), good.size(), &im));
  auto with = [](std::vector<uint8_t> f, int at, uint8_t v) {
    f[at] = v;
    return f;
  };
  const std::vector<std::pair<std::string, std::vector<uint8_t>>> refused = {
      {"32-bit", with(good, 16, 32)},
      {"16-bit", with(good, 16, 16)},
      {"alpha bits", with(good, 17, 8)},
      {"right to left", with(good, 17, 0x10)},
      {"interleaved", with(good, 17, 0x40)},
      {"colour map", with(good, 1, 1)},
      {"colour-mapped type", with(good, 2, 1)},
      {"no image", with(good, 2, 0)},
      {"zero width", with(with(good, 12, 0), 13, 0)},
      {"truncated raw", std::vector<uint8_t>(good.begin(), good.end() - 1)},
      {"truncated rle", std::vector<uint8_t>(good_rle.begin(), good_rle.end() - 1)},
      {"header only", std::vector<uint8_t>(good.begin(), good.begin() + 18)},
      {"short header", std::vector<uint8_t>(good.begin(), good.begin() + 17)},
      {"id past the end", with(std::vector<uint8_t>(good.begin(), good.begin() + 20), 0, 200)},
  };
  for (const auto& [what, bytes] : refused)
    EXPECT_FALSE(DecodeTga(bytes.data(), bytes.size(), &im)) << what;
  // A run-length packet that runs past the last pixel is damage.
  std::vector<uint8_t> over(good.begin(), good.begin() + 18);
  over[2] = 10;
  over.push_back(0xFF);  // a run of 128 pixels in an image of 120
  over.insert(over.end(), {1, 2, 3});
  EXPECT_FALSE(DecodeTga(over.data(), over.size(), &im));
  EXPECT_FALSE(DecodeTga(nullptr, 0, &im));

  // A damaged file of a kind tga.h takes: LoadLinearImage answers as the
  // module does (here: no image), and a 32-bit file is the module's.
  TempFolder tmp("occ_tga");
  const std::string truncated = (tmp.path() / "truncated.tga").string();
  WriteFile(truncated, std::vector<uint8_t>(good.begin(), good.begin() + 40));
  LinearImage a, b;
  std::string ea, eb;
  const bool ra = LoadLinearImage(truncated, &a, &ea);
  const bool rb = LoadLinearImageWithModule(truncated, &b, &eb);
  EXPECT_EQ(ra, rb);
  EXPECT_EQ(ea, eb);
  const std::string holy = std::string(OCC_MODELS_DIR) + "/SMD/holygrail.tga";  // 32-bit
  EXPECT_FALSE(ReadsWithoutModule(holy));
  EXPECT_TRUE(LoadLinearImage(holy, &a, &ea)) << ea;
  EXPECT_FALSE(ReadsWithoutModule(std::string(OCC_MODELS_DIR) + "/OBJ/SpiderTex.jpg"));
}

}  // namespace
}  // namespace occ::render
