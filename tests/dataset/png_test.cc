// PNG round trips, determinism and errors; OpenImageIO decodes our files
// independently of libpng's reader path used by png_io.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <limits>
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

// ---- The writer (issue 17): random images of every kind we write, every
// option, decoded by libpng through OpenImageIO (which checks zlib's
// Adler-32), by zlib's inflate of the IDAT stream, and by our reader.

uint32_t Be32(const std::string& s, size_t at) {
  return (uint32_t{static_cast<uint8_t>(s[at])} << 24) |
         (uint32_t{static_cast<uint8_t>(s[at + 1])} << 16) |
         (uint32_t{static_cast<uint8_t>(s[at + 2])} << 8) |
         uint32_t{static_cast<uint8_t>(s[at + 3])};
}

struct Chunk {
  std::string type, data;
};

// The chunks of a PNG file, each CRC checked with zlib's crc32.
std::vector<Chunk> Chunks(const std::string& png) {
  std::vector<Chunk> out;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  for (size_t pos = 8; pos + 12 <= png.size();) {
    const uint32_t n = Be32(png, pos);
    if (pos + 12 + n > png.size()) {
      ADD_FAILURE() << "chunk past the end";
      break;
    }
    Chunk c{png.substr(pos + 4, 4), png.substr(pos + 8, n)};
    const uint32_t crc = static_cast<uint32_t>(
        crc32(0, reinterpret_cast<const Bytef*>(png.data() + pos + 4), 4 + n));
    EXPECT_EQ(Be32(png, pos + 8 + n), crc) << c.type;
    out.push_back(c);
    pos += 12 + n;
  }
  return out;
}

std::string Be32String(uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
          static_cast<char>(v)};
}

// A PNG file of these chunks, CRCs computed by zlib.
std::string Assemble(const std::vector<Chunk>& chunks) {
  std::string out("\x89PNG\r\n\x1a\n", 8);
  for (const Chunk& c : chunks) {
    const std::string body = c.type + c.data;
    out += Be32String(static_cast<uint32_t>(c.data.size())) + body +
           Be32String(static_cast<uint32_t>(
               crc32(0, reinterpret_cast<const Bytef*>(body.data()), body.size())));
  }
  return out;
}

// The filtered rows the IDAT stream inflates to (zlib checks the stream's
// Adler-32), unfiltered here by the specification's rules.
std::vector<uint8_t> InflateAndUnfilter(const std::string& png, int bpp) {
  const std::vector<Chunk> chunks = Chunks(png);
  EXPECT_GE(chunks.size(), 3u);
  EXPECT_EQ(chunks.front().type, "IHDR");
  EXPECT_EQ(chunks.back().type, "IEND");
  const uint32_t w = Be32(chunks[0].data, 0), h = Be32(chunks[0].data, 4);
  std::string z;
  for (const Chunk& c : chunks)
    if (c.type == "IDAT") z += c.data;
  const size_t row = size_t{w} * bpp;
  std::vector<uint8_t> filtered((row + 1) * h + 1);
  uLongf n = filtered.size();
  EXPECT_EQ(uncompress(filtered.data(), &n, reinterpret_cast<const Bytef*>(z.data()), z.size()),
            Z_OK);
  EXPECT_EQ(n, (row + 1) * h);
  std::vector<uint8_t> out(row * h);
  for (size_t y = 0; y < h; ++y) {
    const uint8_t type = filtered[y * (row + 1)];
    EXPECT_LE(type, 4);
    for (size_t i = 0; i < row; ++i) {
      const int x = filtered[y * (row + 1) + 1 + i];
      const int a = i >= size_t(bpp) ? out[y * row + i - bpp] : 0;
      const int b = y > 0 ? out[(y - 1) * row + i] : 0;
      const int c = i >= size_t(bpp) && y > 0 ? out[(y - 1) * row + i - bpp] : 0;
      int pred = 0;
      if (type == 1) pred = a;
      if (type == 2) pred = b;
      if (type == 3) pred = (a + b) / 2;
      if (type == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      out[y * row + i] = static_cast<uint8_t>(x + pred);
    }
  }
  return out;
}

// Random images: noise, flat regions, runs of random length (1 to 700, so
// copies of every length and the splits at 258 occur), repeated rows.
template <typename T>
std::vector<T> RandomPixels(int w, int h, int channels, int style, std::mt19937* rng) {
  const int n = w * h * channels;
  std::vector<T> px(n);
  std::uniform_int_distribution<int> value(0, std::numeric_limits<T>::max());
  if (style == 0) {  // noise
    for (T& v : px) v = static_cast<T>(value(*rng));
  } else {  // runs of two or three values, rows repeated at random
    const T palette[3] = {0, std::numeric_limits<T>::max(), static_cast<T>(value(*rng))};
    std::uniform_int_distribution<int> run(1, 700), pick(0, style == 1 ? 1 : 2), coin(0, 3);
    int i = 0;
    while (i < n) {
      const int len = std::min(run(*rng), n - i);
      const T v = palette[pick(*rng)];
      std::fill(px.begin() + i, px.begin() + i + len, v);
      i += len;
    }
    for (int y = 1; y < h; ++y) {
      if (coin(*rng) != 0)
        std::copy(px.begin() + (y - 1) * w * channels, px.begin() + y * w * channels,
                  px.begin() + y * w * channels);
    }
  }
  return px;
}

std::vector<PngOptions> EveryOption() {
  std::vector<PngOptions> all;
  for (int level : {-1, 0, 1, 9})
    for (bool fixed : {true, false})
      for (bool rle : {false, true}) all.push_back(PngOptions{level, fixed, rle});
  return all;
}

TEST(Png, RandomImagesOfEveryKindRoundTripThroughLibpngZlibAndOurReader) {
  test::TempFolder dir;
  std::mt19937 rng(17);
  const std::pair<int, int> sizes[] = {{1, 1},   {1, 9},     {9, 1},  {2, 3},
                                       {37, 23}, {160, 120}, {641, 5}};
  int files = 0;
  for (const auto& [w, h] : sizes) {
    for (int style = 0; style < 3; ++style) {
      const ImageRgb8 rgb{w, h, RandomPixels<uint8_t>(w, h, 3, style, &rng)};
      const ImageGray8 gray{w, h, RandomPixels<uint8_t>(w, h, 1, style, &rng)};
      const ImageGray16 depth{w, h, RandomPixels<uint16_t>(w, h, 1, style, &rng)};
      std::vector<uint8_t> depth_be(2 * depth.data.size());
      for (size_t i = 0; i < depth.data.size(); ++i) {
        depth_be[2 * i] = static_cast<uint8_t>(depth.data[i] >> 8);
        depth_be[2 * i + 1] = static_cast<uint8_t>(depth.data[i]);
      }
      for (const PngOptions& o : EveryOption()) {
        SCOPED_TRACE(testing::Message()
                     << w << "x" << h << " style " << style << " level " << o.zlib_level
                     << " fixed " << o.fixed_filter << " rle " << o.rle);
        const fs::path p = dir.path() / ("im" + std::to_string(files++) + ".png");
        int ow, oh, ch;
        WritePng(p, rgb, o);
        EXPECT_EQ(ReadFileBytes(p), EncodePng(rgb, o));
        EXPECT_EQ(ReadPngRgb8(p).data, rgb.data);
        EXPECT_EQ(InflateAndUnfilter(ReadFileBytes(p), 3), rgb.data);
        EXPECT_EQ(ReadWithOiio<uint8_t>(p, &ow, &oh, &ch), rgb.data);
        EXPECT_EQ(ch, 3);
        WritePng(p, gray, o);
        EXPECT_EQ(ReadPngGray8(p).data, gray.data);
        EXPECT_EQ(InflateAndUnfilter(ReadFileBytes(p), 1), gray.data);
        EXPECT_EQ(ReadWithOiio<uint8_t>(p, &ow, &oh, &ch), gray.data);
        EXPECT_EQ(ch, 1);
        WritePng(p, depth, o);
        EXPECT_EQ(ReadPngGray16(p).data, depth.data);
        EXPECT_EQ(InflateAndUnfilter(ReadFileBytes(p), 2), depth_be);
        EXPECT_EQ(ReadWithOiio<uint16_t>(p, &ow, &oh, &ch), depth.data);
        EXPECT_EQ(ow, w);
        EXPECT_EQ(oh, h);
      }
    }
  }
}

// Masks as the generator writes them (the rle option): rows longer than
// deflate's 32 KB window (no copies from the row above), all-zero and
// all-set images, and one set pixel.
TEST(Png, RunLengthMasksOfWideRowsAndConstantImagesRoundTrip) {
  std::mt19937 rng(3);
  PngOptions rle;
  rle.rle = true;
  std::vector<ImageGray8> masks;
  masks.push_back({40000, 3, RandomPixels<uint8_t>(40000, 3, 1, 1, &rng)});
  masks.push_back({32767, 2, RandomPixels<uint8_t>(32767, 2, 1, 1, &rng)});
  masks.push_back({640, 480, std::vector<uint8_t>(640 * 480, 0)});
  masks.push_back({640, 480, std::vector<uint8_t>(640 * 480, 255)});
  ImageGray8 one{640, 480, std::vector<uint8_t>(640 * 480, 0)};
  one.data[321 * 640 + 17] = 255;
  masks.push_back(one);
  for (const ImageGray8& m : masks) {
    const std::string bytes = EncodePng(m, rle);
    EXPECT_EQ(InflateAndUnfilter(bytes, 1), m.data) << m.width;
    EXPECT_EQ(DecodePngGray8(bytes, "m.png").data, m.data) << m.width;
  }
  // A blank 640x480 mask is one run of 307,680 bytes (480 rows, each its
  // filter type byte): deflate copies at most 258 bytes, so at least 1,193
  // copies; with codes fitted to them, 2 bits each (one for the length, one
  // for the distance): about 300 bytes, and a file of under 400.
  EXPECT_LT(EncodePng(masks[2], rle).size(), 400u);
}

// Damaged and unusual files the fast reader leaves to libpng decode as
// libpng decodes them: a wrong Adler-32 (libpng is told to ignore it), a
// text chunk, several IDAT chunks.
TEST(Png, FilesOutsideTheFastReaderAreReadByLibpng) {
  std::mt19937 rng(5);
  const ImageRgb8 rgb{50, 20, RandomPixels<uint8_t>(50, 20, 3, 2, &rng)};
  const std::vector<Chunk> chunks = Chunks(EncodePng(rgb));
  ASSERT_EQ(chunks.size(), 3u);
  // Adler-32 (the stream's last 4 bytes) changed, the chunk's CRC made right.
  std::vector<Chunk> adler = chunks;
  adler[1].data.back() = static_cast<char>(adler[1].data.back() ^ 1);
  EXPECT_EQ(DecodePngRgb8(Assemble(adler), "adler.png").data, rgb.data);
  // A text chunk after the header.
  std::vector<Chunk> text = chunks;
  text.insert(text.begin() + 1, Chunk{"tEXt", std::string("Comment\0hello", 13)});
  EXPECT_EQ(DecodePngRgb8(Assemble(text), "text.png").data, rgb.data);
  // The stream cut into IDAT chunks of 1 to 7 bytes.
  std::vector<Chunk> split = {chunks[0]};
  for (size_t at = 0; at < chunks[1].data.size();) {
    const size_t n = 1 + at % 7;
    split.push_back({"IDAT", chunks[1].data.substr(at, n)});
    at += n;
  }
  split.push_back(chunks[2]);
  EXPECT_EQ(DecodePngRgb8(Assemble(split), "split.png").data, rgb.data);
  // No IEND: libpng's whole-image read needs it.
  std::vector<Chunk> open_end(chunks.begin(), chunks.end() - 1);
  EXPECT_THROW(DecodePngRgb8(Assemble(open_end), "open.png"), Error);
  // The stream one byte short, CRC made right: bad input naming the file.
  std::vector<Chunk> cut = chunks;
  cut[1].data.pop_back();
  try {
    DecodePngRgb8(Assemble(cut), "cut.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), "cut.png");
  }
}

// ReadPngGray8Top: the rows asked for as a whole read gives them, the rest
// zero.
TEST(Png, TopRowsAreTheImagesRowsAndTheRestZero) {
  test::TempFolder dir;
  std::mt19937 rng(9);
  const ImageGray8 m{64, 40, RandomPixels<uint8_t>(64, 40, 1, 1, &rng)};
  const fs::path p = dir.path() / "m.png";
  PngOptions rle;
  rle.rle = true;
  WritePng(p, m, rle);
  for (int rows : {0, 1, 17, 40, 99}) {
    const ImageGray8 top = ReadPngGray8Top(p, rows);
    ASSERT_EQ(top.data.size(), m.data.size());
    for (size_t i = 0; i < m.data.size(); ++i) {
      ASSERT_EQ(top.data[i], static_cast<int>(i / 64) < rows ? m.data[i] : 0) << rows << " " << i;
    }
  }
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

// QuantiseDepth (which rounds without std::round) against BOP's rule
// written out with it: value = round(depth * (1 / scale)) where that is in
// [1, 65535] (halves away from zero), else 0; random depths, halves of the
// step and their neighbours, the ends of the range, NaN and infinities.
TEST(Png, QuantiseDepthIsRoundOfDepthOverScale) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> mm(-10.f, 7000.f);
  for (const double scale : {0.1, 1.0, 0.25}) {
    std::vector<float> depth(20000);
    for (float& d : depth) d = mm(rng);
    for (int k = 0; k < 2000; ++k) {  // halves and near-halves of the step
      const double steps = std::uniform_int_distribution<int>(0, 70000)(rng) + 0.5;
      depth[k] = static_cast<float>(steps * scale);
      depth[2000 + k] = std::nextafter(depth[k], 0.f);
      depth[4000 + k] = std::nextafter(depth[k], 1e9f);
    }
    for (float end : {65535.f, 65535.5f, 65536.f, 0.5f, 0.f}) {
      depth.push_back(static_cast<float>(end * scale));
      depth.push_back(std::nextafter(static_cast<float>(end * scale), 0.f));
      depth.push_back(std::nextafter(static_cast<float>(end * scale), 1e9f));
    }
    depth.push_back(std::numeric_limits<float>::infinity());
    depth.push_back(-std::numeric_limits<float>::infinity());
    depth.push_back(std::nanf(""));
    depth.push_back(-0.f);
    const ImageGray16 q = QuantiseDepth(static_cast<int>(depth.size()), 1, depth.data(), scale);
    for (size_t i = 0; i < depth.size(); ++i) {
      const double d = depth[i];
      const double v = std::isfinite(d) && d > 0 ? std::round(d * (1.0 / scale)) : 0.0;
      ASSERT_EQ(q.data[i], v <= 65535.0 ? static_cast<uint16_t>(v) : 0)
          << "depth " << depth[i] << " scale " << scale;
    }
  }
}

}  // namespace
}  // namespace occ
