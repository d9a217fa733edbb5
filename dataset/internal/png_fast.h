// png_io's own writer and fast reader (dataset/png_io.h says what they do),
// and the scratch memory they keep between images (PngScratch::Impl).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dataset/png_io.h"

struct libdeflate_compressor;
struct libdeflate_decompressor;

namespace occ {

namespace png_internal {

class RunDeflater;

// The filter types of the PNG specification (section 9.2).
enum PngFilterType : uint8_t { kFilterNone = 0, kFilterSub = 1 };

enum class Want { kRgb8, kGray8, kGray16 };

// Where decoded rows go: `pixels` (grown, never shrunk, so a buffer reused
// for images of one size is allocated once), or, when `pixels16` is set,
// straight into 16-bit storage.
struct Decoded {
  int width = 0, height = 0;
  std::vector<uint8_t>* pixels = nullptr;
  std::vector<uint16_t>* pixels16 = nullptr;
  std::vector<uint8_t*> rows;
  int rows_needed = -1;  // >= 0: only the first rows_needed rows are read
};

struct FastJob {
  int width, height, bit_depth, color_type, bpp;
  const uint8_t* pixels;
  size_t row_bytes;
  PngFilterType filter;
  bool runs;  // RunDeflate instead of libdeflate
  int level;  // libdeflate's
};

bool HostIsLittleEndian();

// The file for job into *out (occbench's writer: chunks written here, the
// zlib stream by libdeflate or, for masks, by the run-length deflate).
void EncodeFast(const FastJob& job, PngScratch::Impl& s, std::string* out);

// Decodes into d when the file is of the kind occbench writes and whole;
// false (d's buffer in any state) otherwise, for libpng to decide.
bool DecodeFast(const uint8_t* data, size_t size, Want want, PngScratch::Impl& s, Decoded* d);

}  // namespace png_internal

// What a PngScratch holds: libdeflate's compressors (one per level; allocating
// one costs more than compressing a mask) and decompressor, the filtered rows
// and zlib stream (buffers), the run-length deflate's tokens and runs, and
// WritePng's file. Buffers are not kept past 64 MB.
struct PngScratch::Impl {
  Impl();
  ~Impl();
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  libdeflate_compressor* Compressor(int level);
  libdeflate_decompressor* Decompressor();

  libdeflate_compressor* compressors[13] = {};
  libdeflate_decompressor* decompressor = nullptr;
  std::vector<uint8_t> buffers[3];
  std::unique_ptr<png_internal::RunDeflater> deflater;
  std::vector<std::pair<uint8_t, size_t>> runs;
  std::string file;
};

}  // namespace occ
