#include "dataset/png_io.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <new>
#include <queue>
#include <type_traits>

#include "dataset/atomic_io.h"
#include "dataset/internal/png_fast.h"
#include "util/error.h"

namespace occ {

namespace {

using png_internal::Decoded;
using png_internal::DecodeFast;
using png_internal::EncodeFast;
using png_internal::FastJob;
using png_internal::HostIsLittleEndian;
using png_internal::kFilterNone;
using png_internal::kFilterSub;
using png_internal::Want;

// The caller's scratch, or one of this call's own when it gave none.
class ScratchOf {
 public:
  explicit ScratchOf(PngScratch* given) : given_(given) {
    if (given_ == nullptr) own_ = std::make_unique<PngScratch>();
  }
  PngScratch::Impl& impl() { return given_ != nullptr ? given_->impl() : own_->impl(); }

 private:
  PngScratch* given_;
  std::unique_ptr<PngScratch> own_;
};

// The most bytes libpng may allocate for one chunk read whole (text,
// colour profiles): see DecodeRaw.
constexpr png_alloc_size_t kMaxPngChunkBytes = 8 * 1000 * 1000;

// libpng reports errors through longjmp; nothing between setjmp and libpng
// owns a C++ object with a destructor, so every owned buffer lives in the
// caller's frame and is reached through a pointer.
struct ErrorState {
  char message[256] = {0};
};

void OnError(png_structp png, png_const_charp msg) {
  auto* state = static_cast<ErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof(state->message), "%s", msg);
  png_longjmp(png, 1);
}

void OnWarning(png_structp, png_const_charp) {}

void OnWrite(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  try {
    out->append(reinterpret_cast<const char*>(data), n);
  } catch (const std::bad_alloc&) {
    png_error(png, "out of memory");
  }
}

void OnFlush(png_structp) {}

struct EncodeJob {
  int width, height, bit_depth, color_type;
  const uint8_t* pixels;
  size_t row_bytes;
  PngOptions options;
  std::string* out;
};

// libpng and zlib, with libpng's adaptive filter choice (fixed_filter false).
bool EncodeLibpng(const EncodeJob& job, ErrorState* err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, err, OnError, OnWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, job.out, OnWrite, OnFlush);
  png_set_IHDR(png, info, job.width, job.height, job.bit_depth, job.color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (job.options.zlib_level >= 0) {
    png_set_compression_level(png, job.options.zlib_level);
  }
  if (job.options.rle) png_set_compression_strategy(png, Z_RLE);
  png_write_info(png, info);
  if (job.bit_depth == 16 && HostIsLittleEndian()) png_set_swap(png);
  for (int y = 0; y < job.height; ++y) {
    png_write_row(png, const_cast<png_bytep>(job.pixels + y * job.row_bytes));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

void Encode(int width, int height, int bit_depth, int color_type, int channels, const void* pixels,
            size_t size_bytes, const PngOptions& options, PngScratch::Impl& s, std::string* out) {
  const size_t row_bytes = static_cast<size_t>(width) * channels * (bit_depth / 8);
  if (width <= 0 || height <= 0 || size_bytes != row_bytes * height) {
    throw Failure("EncodePng: image of " + std::to_string(width) + "x" + std::to_string(height) +
                  " with " + std::to_string(size_bytes) + " bytes of data");
  }
  if (options.zlib_level < -1 || options.zlib_level > 9) {
    throw Failure("EncodePng: zlib level must be -1..9");
  }
  if (options.fixed_filter) {
    FastJob job{width,
                height,
                bit_depth,
                color_type,
                channels * (bit_depth / 8),
                static_cast<const uint8_t*>(pixels),
                row_bytes,
                kFilterNone,
                false,
                options.zlib_level < 0 ? 6 : options.zlib_level};
    // Measured on the presets' frames (tests/dataset/png_benchmark.cc):
    // None for colour, Sub for depth.
    if (bit_depth == 16) job.filter = kFilterSub;
    job.runs = options.rle && bit_depth == 8 && channels == 1;
    EncodeFast(job, s, out);
    return;
  }
  out->clear();
  out->reserve(size_bytes / 2 + 1024);
  ErrorState err;
  const EncodeJob job{
      width,     height,  bit_depth, color_type, static_cast<const uint8_t*>(pixels),
      row_bytes, options, out};
  if (!EncodeLibpng(job, &err)) {
    throw Failure(std::string("PNG encoding failed: ") + err.message);
  }
}

struct Source {
  const uint8_t* data;
  size_t size;
  size_t pos;
};

void OnRead(png_structp png, png_bytep out, png_size_t n) {
  auto* src = static_cast<Source*>(png_get_io_ptr(png));
  if (src->size - src->pos < n) png_error(png, "file is truncated");
  std::memcpy(out, src->data + src->pos, n);
  src->pos += n;
}

const char* ColorTypeName(int color_type) {
  switch (color_type) {
    case PNG_COLOR_TYPE_GRAY:
      return "greyscale";
    case PNG_COLOR_TYPE_GRAY_ALPHA:
      return "greyscale+alpha";
    case PNG_COLOR_TYPE_PALETTE:
      return "palette";
    case PNG_COLOR_TYPE_RGB:
      return "RGB";
    case PNG_COLOR_TYPE_RGB_ALPHA:
      return "RGBA";
  }
  return "unknown";
}

bool DecodeRaw(Source* src, Want want, Decoded* out, ErrorState* err) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, err, OnError, OnWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, src, OnRead);
  png_set_user_limits(png, 1 << 16, 1 << 16);
  // libpng allocates an ancillary chunk (text, iCCP, ...) at its declared
  // length before reading it: found by fuzz_png, an 82-byte file declaring
  // an iTXt of 1.6 GB made it allocate and touch 1.6 GB (the chunk malloc
  // limit did not stop it). None of them bears on the pixels we read: they
  // are skipped unread (the skip reads through OnRead, which stops at the
  // end of the bytes), and any other chunk is bounded to 8 MB.
  static const png_byte kSkipped[] = {'i', 'C', 'C', 'P', '\0', 'i', 'T', 'X', 't', '\0',
                                      't', 'E', 'X', 't', '\0', 'z', 'T', 'X', 't', '\0',
                                      's', 'P', 'L', 'T', '\0', 'e', 'X', 'I', 'f', '\0',
                                      'p', 'C', 'A', 'L', '\0', 's', 'C', 'A', 'L', '\0'};
  png_set_keep_unknown_chunks(png, PNG_HANDLE_CHUNK_NEVER, kSkipped,
                              static_cast<int>(sizeof(kSkipped) / 5));
  png_set_chunk_malloc_max(png, kMaxPngChunkBytes);
#ifdef PNG_IGNORE_ADLER32
  // Every IDAT chunk's CRC-32 is still checked (libpng's default for
  // critical chunks), which catches any damaged byte; zlib's Adler-32 over
  // the inflated pixels would check them a second time, at 7 % of a
  // detector's time.
  png_set_option(png, PNG_IGNORE_ADLER32, PNG_OPTION_ON);
#endif
  png_read_info(png, info);
  const int color_type = png_get_color_type(png, info);
  const int bit_depth = png_get_bit_depth(png, info);
  const bool grey = color_type == PNG_COLOR_TYPE_GRAY;
  int channels = 1, bytes = 1;
  if (want == Want::kRgb8) {
    channels = 3;
    if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (color_type == PNG_COLOR_TYPE_GRAY || color_type == PNG_COLOR_TYPE_GRAY_ALPHA) {
      if (bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
      png_set_gray_to_rgb(png);
    }
    if (bit_depth == 16) png_set_strip_16(png);
    if (color_type & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  } else if (want == Want::kGray8) {
    if (!grey || bit_depth > 8) {
      std::snprintf(err->message, sizeof(err->message),
                    "expected an 8-bit greyscale PNG (a mask), found %d-bit %s", bit_depth,
                    ColorTypeName(color_type));
      png_destroy_read_struct(&png, &info, nullptr);
      return false;
    }
    if (bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  } else {
    bytes = 2;
    if (!grey || bit_depth != 16) {
      std::snprintf(err->message, sizeof(err->message),
                    "expected a 16-bit greyscale PNG (depth), found %d-bit %s", bit_depth,
                    ColorTypeName(color_type));
      png_destroy_read_struct(&png, &info, nullptr);
      return false;
    }
    if (HostIsLittleEndian()) png_set_swap(png);
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  out->width = static_cast<int>(png_get_image_width(png, info));
  out->height = static_cast<int>(png_get_image_height(png, info));
  const size_t row_bytes = static_cast<size_t>(out->width) * channels * bytes;
  if (png_get_rowbytes(png, info) != row_bytes) {
    png_error(png, "unexpected row size after conversion");
  }
  if (static_cast<size_t>(out->width) * out->height > (size_t{1} << 28)) {
    png_error(png, "image too large");
  }
  // A bad_alloc must not cross libpng's frames: turn it into png_error.
  bool allocated = true;
  uint8_t* base = nullptr;
  try {
    if (out->pixels16 != nullptr) {
      out->pixels16->resize(row_bytes * out->height / 2);
      base = reinterpret_cast<uint8_t*>(out->pixels16->data());
    } else {
      out->pixels->resize(row_bytes * out->height);
      base = out->pixels->data();
    }
    out->rows.resize(out->height);
  } catch (const std::bad_alloc&) {
    allocated = false;
  }
  if (!allocated) png_error(png, "out of memory");
  for (int y = 0; y < out->height; ++y) {
    out->rows[y] = base + y * row_bytes;
  }
  if (out->rows_needed >= 0 && out->rows_needed < out->height &&
      png_get_interlace_type(png, info) == PNG_INTERLACE_NONE) {
    for (int y = 0; y < out->rows_needed; ++y) png_read_row(png, out->rows[y], nullptr);
    std::memset(base + out->rows_needed * row_bytes, 0,
                (out->height - out->rows_needed) * row_bytes);
  } else {
    png_read_image(png, out->rows.data());
    png_read_end(png, nullptr);
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

// Decodes into *image, reusing its buffer. On failure *image is left empty
// (width and height 0), never half-filled.
template <typename Image>
void DecodeInto(const std::string& bytes, Want want, const std::string& file, PngScratch* scratch,
                Image* image, int rows_needed = -1) {
  image->width = image->height = 0;
  Source src{reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), 0};
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0) {
    image->data.clear();
    throw BadInput(file, "", "not a PNG file");
  }
  Decoded d;
  d.rows_needed = rows_needed;
  if constexpr (std::is_same_v<Image, ImageGray16>) {
    d.pixels16 = &image->data;
  } else {
    d.pixels = &image->data;
  }
  ScratchOf use(scratch);
  if (DecodeFast(src.data, src.size, want, use.impl(), &d)) {
    image->width = d.width;
    image->height = d.height;
    return;
  }
  ErrorState err;
  if (!DecodeRaw(&src, want, &d, &err)) {
    image->data.clear();
    throw BadInput(file, "", std::string("bad PNG: ") + err.message);
  }
  image->width = d.width;
  image->height = d.height;
}

}  // namespace

std::string EncodePng(const ImageRgb8& image, const PngOptions& options, PngScratch* scratch) {
  ScratchOf use(scratch);
  std::string out;
  Encode(image.width, image.height, 8, PNG_COLOR_TYPE_RGB, 3, image.data.data(), image.data.size(),
         options, use.impl(), &out);
  return out;
}

std::string EncodePng(const ImageGray8& image, const PngOptions& options, PngScratch* scratch) {
  ScratchOf use(scratch);
  std::string out;
  Encode(image.width, image.height, 8, PNG_COLOR_TYPE_GRAY, 1, image.data.data(), image.data.size(),
         options, use.impl(), &out);
  return out;
}

std::string EncodePng(const ImageGray16& image, const PngOptions& options, PngScratch* scratch) {
  ScratchOf use(scratch);
  std::string out;
  Encode(image.width, image.height, 16, PNG_COLOR_TYPE_GRAY, 1, image.data.data(),
         image.data.size() * 2, options, use.impl(), &out);
  return out;
}

namespace {
// The file of WritePng, in the scratch's buffer kept between files.
void WriteEncoded(const std::filesystem::path& path, std::string* buffer) {
  WriteFile(path, *buffer);
  if (buffer->capacity() > (size_t{64} << 20)) std::string().swap(*buffer);
}
}  // namespace

void WritePng(const std::filesystem::path& path, const ImageRgb8& image, const PngOptions& options,
              PngScratch* scratch) {
  ScratchOf use(scratch);
  std::string& out = use.impl().file;
  Encode(image.width, image.height, 8, PNG_COLOR_TYPE_RGB, 3, image.data.data(), image.data.size(),
         options, use.impl(), &out);
  WriteEncoded(path, &out);
}

void WritePng(const std::filesystem::path& path, const ImageGray8& image, const PngOptions& options,
              PngScratch* scratch) {
  ScratchOf use(scratch);
  std::string& out = use.impl().file;
  Encode(image.width, image.height, 8, PNG_COLOR_TYPE_GRAY, 1, image.data.data(), image.data.size(),
         options, use.impl(), &out);
  WriteEncoded(path, &out);
}

void WritePng(const std::filesystem::path& path, const ImageGray16& image,
              const PngOptions& options, PngScratch* scratch) {
  ScratchOf use(scratch);
  std::string& out = use.impl().file;
  Encode(image.width, image.height, 16, PNG_COLOR_TYPE_GRAY, 1, image.data.data(),
         image.data.size() * 2, options, use.impl(), &out);
  WriteEncoded(path, &out);
}

ImageRgb8 DecodePngRgb8(const std::string& bytes, const std::string& file, PngScratch* scratch) {
  ImageRgb8 out;
  DecodeInto(bytes, Want::kRgb8, file, scratch, &out);
  return out;
}

ImageGray8 DecodePngGray8(const std::string& bytes, const std::string& file, PngScratch* scratch) {
  ImageGray8 out;
  DecodeInto(bytes, Want::kGray8, file, scratch, &out);
  return out;
}

ImageGray16 DecodePngGray16(const std::string& bytes, const std::string& file,
                            PngScratch* scratch) {
  ImageGray16 out;
  DecodeInto(bytes, Want::kGray16, file, scratch, &out);
  return out;
}

ImageRgb8 ReadPngRgb8(const std::filesystem::path& path, PngScratch* scratch) {
  return DecodePngRgb8(ReadFileBytes(path), path.string(), scratch);
}

ImageGray8 ReadPngGray8(const std::filesystem::path& path, PngScratch* scratch) {
  return DecodePngGray8(ReadFileBytes(path), path.string(), scratch);
}

ImageGray8 ReadPngGray8Top(const std::filesystem::path& path, int rows, PngScratch* scratch) {
  ImageGray8 image;
  DecodeInto(ReadFileBytes(path), Want::kGray8, path.string(), scratch, &image, std::max(rows, 0));
  return image;
}

ImageGray16 ReadPngGray16(const std::filesystem::path& path, PngScratch* scratch) {
  return DecodePngGray16(ReadFileBytes(path), path.string(), scratch);
}

void ReadPngGray8(const std::filesystem::path& path, ImageGray8* image, PngScratch* scratch) {
  DecodeInto(ReadFileBytes(path), Want::kGray8, path.string(), scratch, image);
}

void ReadPngGray16(const std::filesystem::path& path, ImageGray16* image, PngScratch* scratch) {
  DecodeInto(ReadFileBytes(path), Want::kGray16, path.string(), scratch, image);
}

ImageGray16 QuantiseDepth(int width, int height, const float* depth_mm, double depth_scale) {
  if (!(depth_scale > 0) || !std::isfinite(depth_scale)) {
    throw Failure("QuantiseDepth: depth_scale must be positive");
  }
  ImageGray16 out{width, height, {}};
  const size_t n = static_cast<size_t>(width) * height;
  out.data.resize(n);
  const double inv = 1.0 / depth_scale;
  for (size_t i = 0; i < n; ++i) {
    // round(x) (halves away from zero) is in [1, 65535] exactly when
    // 0.5 <= x < 65535.5; NaN and infinity fail the comparisons. x minus
    // its integer part is exact, so this is std::round without its call.
    const double x = depth_mm[i] * inv;
    const bool in_range = x > 0 && x < 65535.5;
    const int r = in_range ? static_cast<int>(x) : 0;
    out.data[i] = static_cast<uint16_t>(in_range ? r + (x - r >= 0.5) : 0);
  }
  return out;
}

ImageGray8 MaskImage(int width, int height, const uint8_t* mask) {
  ImageGray8 out;
  MaskImage(width, height, mask, &out);
  return out;
}

void MaskImage(int width, int height, const uint8_t* mask, ImageGray8* out) {
  out->width = width;
  out->height = height;
  const size_t n = static_cast<size_t>(width) * height;
  out->data.resize(n);
  uint8_t* o = out->data.data();
  for (size_t i = 0; i < n; ++i)  // branch-free: vectorises
    o[i] = static_cast<uint8_t>(-static_cast<int>(mask[i] != 0));
}

}  // namespace occ
