// PNG round trips, determinism and errors; OpenImageIO decodes our files
// independently of libpng's reader path used by png_io.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dataset/atomic_io.h"
#include "dataset/png_io.h"
#include "tests/common/temp_folder.h"
#include "util/error.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

ImageRgb8 TestRgb(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  ImageRgb8 im{w, h, std::vector<uint8_t>(3 * w * h)};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint8_t* p = &im.data[3 * (y * w + x)];
      p[0] = static_cast<uint8_t>(x);
      p[1] = static_cast<uint8_t>(y * 3);
      p[2] = static_cast<uint8_t>(rng());
    }
  }
  return im;
}

ImageGray16 TestDepth(int w, int h) {
  ImageGray16 im{w, h, std::vector<uint16_t>(w * h)};
  for (int i = 0; i < w * h; ++i) im.data[i] = static_cast<uint16_t>(i * 37 + 1);
  im.data[0] = 0;
  im.data[1] = 65535;
  im.data[2] = 0x0102;  // byte order shows
  return im;
}

// Pixels as OpenImageIO reads them (UINT8 or UINT16 per channel).
template <typename T>
std::vector<T> ReadWithOiio(const fs::path& path, int* w, int* h, int* ch) {
  auto in = OIIO::ImageInput::open(path.string());
  EXPECT_TRUE(in) << OIIO::geterror();
  if (!in) return {};
  const OIIO::ImageSpec& spec = in->spec();
  *w = spec.width;
  *h = spec.height;
  *ch = spec.nchannels;
  std::vector<T> out(static_cast<size_t>(*w) * *h * *ch);
  const auto type = sizeof(T) == 1 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
  EXPECT_TRUE(in->read_image(0, 0, 0, *ch, type, out.data()));
  in->close();
  return out;
}

TEST(Png, RgbRoundTripAndIndependentDecode) {
  test::TempFolder dir;
  const ImageRgb8 im = TestRgb(67, 45, 1);
  const fs::path p = dir.path() / "rgb.png";
  WritePng(p, im);
  const ImageRgb8 back = ReadPngRgb8(p);
  EXPECT_EQ(back.width, 67);
  EXPECT_EQ(back.height, 45);
  EXPECT_EQ(back.data, im.data);
  int w, h, ch;
  const auto oiio = ReadWithOiio<uint8_t>(p, &w, &h, &ch);
  EXPECT_EQ(w, 67);
  EXPECT_EQ(h, 45);
  EXPECT_EQ(ch, 3);
  EXPECT_EQ(oiio, im.data);
}

TEST(Png, DepthRoundTripIsBigEndianOnDisk) {
  test::TempFolder dir;
  const ImageGray16 im = TestDepth(31, 17);
  const fs::path p = dir.path() / "depth.png";
  WritePng(p, im);
  EXPECT_EQ(ReadPngGray16(p).data, im.data);
  int w, h, ch;
  const auto oiio = ReadWithOiio<uint16_t>(p, &w, &h, &ch);
  EXPECT_EQ(ch, 1);
  EXPECT_EQ(oiio, im.data);
}

TEST(Png, MaskRoundTrip) {
  test::TempFolder dir;
  std::vector<uint8_t> bits(40 * 30);
  for (size_t i = 0; i < bits.size(); ++i) bits[i] = (i % 7) < 3;
  const ImageGray8 mask = MaskImage(40, 30, bits.data());
  for (size_t i = 0; i < bits.size(); ++i) {
    ASSERT_EQ(mask.data[i], bits[i] ? 255 : 0);
  }
  const fs::path p = dir.path() / "mask.png";
  WritePng(p, mask);
  EXPECT_EQ(ReadPngGray8(p).data, mask.data);
  int w, h, ch;
  EXPECT_EQ(ReadWithOiio<uint8_t>(p, &w, &h, &ch), mask.data);
}

TEST(Png, BytesAreDeterministicAndDependOnlyOnOptions) {
  const ImageRgb8 im = TestRgb(64, 48, 2);
  EXPECT_EQ(EncodePng(im), EncodePng(im));
  const std::string fast = EncodePng(im);
  const std::string standard = EncodePng(im, PngOptions{-1, false});
  EXPECT_NE(fast, standard);
  EXPECT_EQ(DecodePngRgb8(standard, "standard").data, im.data);
  // No tIME or text chunk: the chunk sequence is IHDR, IDAT..., IEND.
  for (const char* chunk : {"tIME", "tEXt", "zTXt", "iTXt"}) {
    EXPECT_EQ(fast.find(chunk), std::string::npos) << chunk;
  }
}

TEST(Png, WrongKindNamesTheFileAndWhatWasExpected) {
  test::TempFolder dir;
  const fs::path p = dir.path() / "000003.png";
  WritePng(p, TestRgb(8, 8, 3));
  try {
    ReadPngGray16(p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), p.string());
    EXPECT_NE(e.message().find("16-bit greyscale"), std::string::npos);
    EXPECT_NE(e.message().find("8-bit RGB"), std::string::npos);
  }
  EXPECT_THROW(ReadPngGray8(p), Error);
  // The RGB reader expands grey images.
  const ImageGray8 g{2, 1, {10, 200}};
  const ImageRgb8 rgb = DecodePngRgb8(EncodePng(g), "g.png");
  EXPECT_EQ(rgb.data, (std::vector<uint8_t>{10, 10, 10, 200, 200, 200}));
}

TEST(Png, TruncatedAndForeignFilesAreBadInput) {
  const std::string bytes = EncodePng(TestRgb(32, 32, 4));
  for (size_t n : {size_t{0}, size_t{7}, size_t{40}, bytes.size() / 2, bytes.size() - 13}) {
    try {
      DecodePngRgb8(bytes.substr(0, n), "cut.png");
      FAIL() << n;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
      EXPECT_EQ(e.file(), "cut.png");
    }
  }
  EXPECT_THROW(DecodePngGray8("{\"json\": true}", "x.png"), Error);
  test::TempFolder dir;
  EXPECT_THROW(ReadPngRgb8(dir.path() / "missing.png"), Error);
}

long PeakRssKb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

// Found by fuzz_png (fuzz/corpus/fuzz_png/oom-itxt-1.6GB.png): libpng
// allocated (and touched) an ancillary chunk at its declared length before
// reading it, 1.6 GB for an 82-byte file. Bad input, and the reader's peak
// memory stays far below the declared length.
TEST(Png, ChunkDeclaringGigabytesIsBadInputWithoutAllocatingThem) {
  // IHDR of a 2x2 16-bit RGBA image, then a chunk claiming 0x63606049 bytes.
  const std::string fuzzed(
      "\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x02\x00\x00\x00"
      "\x02\x10\x06\x00\x00\x00\"&\xd1g\x00\x00\x00\x1ciCCPIDATNG\r\n"
      "\x1a\n\x00\x00\x00\rIJDR\x00\x00\x00\x02\x00\x00\x00\x02\x10"
      "\x06\x00\x00\x00\"c``IiTXt\x82",
      82);
  // One of ours with a text chunk of 1.5 GiB declared after the header.
  std::string ours = EncodePng(TestDepth(4, 3));
  ours.insert(33, std::string("\x60\x00\x00\x00tEXt", 8));
  const long before = PeakRssKb();
  for (const std::string& bytes : {fuzzed, ours}) {
    for (int want = 0; want < 3; ++want) {
      try {
        if (want == 0) DecodePngRgb8(bytes, "big.png");
        if (want == 1) DecodePngGray8(bytes, "big.png");
        if (want == 2) DecodePngGray16(bytes, "big.png");
        FAIL() << "decoded " << want;
      } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::kBadInput) << e.what();
        EXPECT_EQ(e.file(), "big.png");
      }
    }
  }
  EXPECT_LT(PeakRssKb() - before, 200 * 1024) << "peak RSS grew (KiB)";
}

// Decoding into an image that held another one: a larger buffer is reused
// and a smaller one grown, with the same pixels as a fresh decode; after a
// failure the image is empty.
TEST(Png, ReadIntoReusesTheBufferAndIsEmptiedByAFailure) {
  test::TempFolder dir;
  std::vector<uint8_t> big_bits(50 * 40), small_bits(9 * 7);
  for (size_t i = 0; i < big_bits.size(); ++i) big_bits[i] = (i % 5) == 0;
  for (size_t i = 0; i < small_bits.size(); ++i) small_bits[i] = (i % 3) == 1;
  const fs::path big = dir.path() / "big.png", small = dir.path() / "small.png";
  WritePng(big, MaskImage(50, 40, big_bits.data()));
  WritePng(small, MaskImage(9, 7, small_bits.data()));
  ImageGray8 m;
  for (const fs::path& p : {big, small, big, small}) {
    ReadPngGray8(p, &m);
    const ImageGray8 fresh = ReadPngGray8(p);
    EXPECT_EQ(m.width, fresh.width);
    EXPECT_EQ(m.height, fresh.height);
    EXPECT_EQ(m.data, fresh.data) << p;
  }
  const ImageGray16 depth = TestDepth(31, 17);
  const fs::path d = dir.path() / "depth.png";
  WritePng(d, depth);
  ImageGray16 g{3, 2, std::vector<uint16_t>(6, 7)};
  ReadPngGray16(d, &g);
  EXPECT_EQ(g.width, 31);
  EXPECT_EQ(g.height, 17);
  EXPECT_EQ(g.data, depth.data);
  EXPECT_THROW(ReadPngGray16(big, &g), Error);  // 8-bit, not depth
  EXPECT_EQ(g.width, 0);
  EXPECT_EQ(g.height, 0);
  EXPECT_TRUE(g.data.empty());
}

// Reading skips zlib's Adler-32 of the pixels; every chunk's CRC-32 still
// catches a changed byte anywhere in the compressed data.
TEST(Png, AnyChangedByteOfThePixelDataIsBadInput) {
  std::vector<uint8_t> bits(64 * 48);
  for (size_t i = 0; i < bits.size(); ++i) bits[i] = (i / 64 + i % 64) % 9 < 4;
  const std::string bytes = EncodePng(MaskImage(64, 48, bits.data()));
  const size_t idat = bytes.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  const size_t length = (static_cast<uint8_t>(bytes[idat - 4]) << 24) |
                        (static_cast<uint8_t>(bytes[idat - 3]) << 16) |
                        (static_cast<uint8_t>(bytes[idat - 2]) << 8) |
                        static_cast<uint8_t>(bytes[idat - 1]);
  ASSERT_GT(length, 4u);
  int refused = 0, tried = 0;
  for (size_t k = 0; k < length; k += std::max<size_t>(1, length / 40)) {
    std::string bad = bytes;
    bad[idat + 4 + k] = static_cast<char>(bad[idat + 4 + k] ^ 0x10);
    ++tried;
    try {
      DecodePngGray8(bad, "flipped.png");
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
      EXPECT_EQ(e.file(), "flipped.png");
      ++refused;
    }
  }
  EXPECT_EQ(refused, tried);
}

TEST(Png, EncodeRefusesInconsistentImage) {
  ImageRgb8 im{4, 4, std::vector<uint8_t>(10)};
  EXPECT_THROW(EncodePng(im), Error);
  EXPECT_THROW(EncodePng(ImageGray8{}), Error);
}

TEST(Png, QuantiseDepthFollowsBopScale) {
  const float nan = std::nanf("");
  const float depth[6] = {0.f, -5.f, nan, 1234.56f, 6553.5f, 7000.f};
  const ImageGray16 q = QuantiseDepth(6, 1, depth, 0.1);
  EXPECT_EQ(q.data, (std::vector<uint16_t>{0, 0, 0, 12346, 65535, 0}));
  const ImageGray16 mm = QuantiseDepth(6, 1, depth, 1.0);
  EXPECT_EQ(mm.data[3], 1235);
  EXPECT_EQ(mm.data[5], 7000);
}

}  // namespace
}  // namespace occ
