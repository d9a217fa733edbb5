// PNG images of a dataset (libpng): 8-bit RGB (rgb/), 16-bit greyscale depth
// (depth/) and 8-bit greyscale masks (mask/, mask_visib/, 0 or 255 as BOP).
//
// Writing is tuned for throughput (issue 17; tests/dataset/png_benchmark.cc
// measures it): by default the chunks are written here and the image data
// deflated whole by libdeflate at level 1, each kind of image with one fixed
// filter (None for RGB, Sub for depth), and masks (the rle option) by a
// run-length deflate of our own (fixed Huffman codes, runs and repeated
// rows as copies: its cost grows with the runs, not the pixels). The output
// is standard PNG (zlib stream, CRC-32 per chunk, one IDAT chunk per GB).
// fixed_filter false writes through libpng and zlib with libpng's adaptive
// filter choice (smaller, several times slower). The bytes depend only on
// the pixels, the options and the libdeflate version: no time stamp or text
// chunk is written.
//
// Reading: files of the kind written here (IHDR, IDAT..., IEND, the kind
// wanted, not interlaced) are inflated whole by libdeflate and unfiltered
// here; any other file, and any file that path finds damaged, is read by
// libpng, which decides and words the error.
//
// Depth: depth_mm = value * depth_scale (BOP; the scale is written per image
// in scene_camera.json). kDefaultDepthScale = 0.1 mm, as several BOP sets,
// covers 0.1 mm to 6553.5 mm; 0 means no depth (background, or beyond range).
//
// Reading names the file in every error (occ::Error kBadInput).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace occ {

// Row-major, top row first, channels interleaved.
struct ImageRgb8 {
  int width = 0, height = 0;
  std::vector<uint8_t> data;  // 3 * width * height
};

struct ImageGray8 {
  int width = 0, height = 0;
  std::vector<uint8_t> data;  // width * height
};

struct ImageGray16 {
  int width = 0, height = 0;
  std::vector<uint16_t> data;  // width * height, host byte order
};

struct PngOptions {
  int zlib_level = 1;        // deflate level 0..9, or -1 for 6
  bool fixed_filter = true;  // false: libpng's adaptive filter choice and zlib
  // 8-bit greyscale (masks): runs only, no string matching (with
  // fixed_filter, occbench's run-length deflate, level ignored; without,
  // zlib's Z_RLE strategy). Far faster on masks, whose rows are long runs or
  // repeat the row above; poor on noisy images (at most 9 bits a byte).
  bool rle = false;
};

inline constexpr double kDefaultDepthScale = 0.1;

// Scratch memory of the codec, kept between images: libdeflate's compressors
// and decompressor, the filtered rows and the zlib stream, the run-length
// deflate's tokens, WritePng's file (each new buffer of a 640x480 frame's size
// costs page faults; allocating a compressor costs more than compressing a
// mask). Owned by the caller, one per thread or task (util/threads.h's
// policy); a function below given none uses one of its own for that call.
class PngScratch {
 public:
  PngScratch();
  ~PngScratch();
  PngScratch(PngScratch&&) noexcept;
  PngScratch& operator=(PngScratch&&) noexcept;
  struct Impl;  // dataset/internal/png_fast.h
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// The encoded file. Failure when the image is empty or its data has the
// wrong size.
std::string EncodePng(const ImageRgb8& image, const PngOptions& options = {},
                      PngScratch* scratch = nullptr);
std::string EncodePng(const ImageGray8& image, const PngOptions& options = {},
                      PngScratch* scratch = nullptr);
std::string EncodePng(const ImageGray16& image, const PngOptions& options = {},
                      PngScratch* scratch = nullptr);

// EncodePng + WriteFile (no rename: for files inside a StagedDirectory).
void WritePng(const std::filesystem::path& path, const ImageRgb8& image,
              const PngOptions& options = {}, PngScratch* scratch = nullptr);
void WritePng(const std::filesystem::path& path, const ImageGray8& image,
              const PngOptions& options = {}, PngScratch* scratch = nullptr);
void WritePng(const std::filesystem::path& path, const ImageGray16& image,
              const PngOptions& options = {}, PngScratch* scratch = nullptr);

// Decoding; `file` names the source in errors.
// RGB: any 8-bit or 16-bit PNG; grey and palette images are expanded, alpha
// is dropped, 16-bit channels are reduced to 8 bits.
ImageRgb8 DecodePngRgb8(const std::string& bytes, const std::string& file,
                        PngScratch* scratch = nullptr);
// Masks: greyscale of at most 8 bits (1, 2 and 4 bits are expanded).
ImageGray8 DecodePngGray8(const std::string& bytes, const std::string& file,
                          PngScratch* scratch = nullptr);
// Depth: exactly 16-bit greyscale.
ImageGray16 DecodePngGray16(const std::string& bytes, const std::string& file,
                            PngScratch* scratch = nullptr);

ImageRgb8 ReadPngRgb8(const std::filesystem::path& path, PngScratch* scratch = nullptr);
ImageGray8 ReadPngGray8(const std::filesystem::path& path, PngScratch* scratch = nullptr);
ImageGray16 ReadPngGray16(const std::filesystem::path& path, PngScratch* scratch = nullptr);
// The first `rows` rows of an 8-bit greyscale PNG (the rest zero, neither
// inflated nor checked; an interlaced file is read whole): for masks whose
// set pixels are known to end above that row.
ImageGray8 ReadPngGray8Top(const std::filesystem::path& path, int rows,
                           PngScratch* scratch = nullptr);
// The same into *image, reusing its buffer: reading many images of one size
// allocates (and page-faults) once. *image is empty after a failure.
void ReadPngGray8(const std::filesystem::path& path, ImageGray8* image,
                  PngScratch* scratch = nullptr);
void ReadPngGray16(const std::filesystem::path& path, ImageGray16* image,
                   PngScratch* scratch = nullptr);

// value = round(depth_mm / depth_scale); 0 where depth_mm is not finite,
// not positive, or rounds to more than 65535.
ImageGray16 QuantiseDepth(int width, int height, const float* depth_mm,
                          double depth_scale = kDefaultDepthScale);

// 255 where mask is nonzero, else 0 (BOP mask PNGs).
ImageGray8 MaskImage(int width, int height, const uint8_t* mask);
// The same into *out, reusing its buffer.
void MaskImage(int width, int height, const uint8_t* mask, ImageGray8* out);

}  // namespace occ
