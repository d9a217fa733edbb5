#include "dataset/internal/png_fast.h"

#include <libdeflate.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>
#include <queue>

#include "util/error.h"

namespace occ {

PngScratch::PngScratch() : impl_(std::make_unique<Impl>()) {}
PngScratch::~PngScratch() = default;
PngScratch::PngScratch(PngScratch&&) noexcept = default;
PngScratch& PngScratch::operator=(PngScratch&&) noexcept = default;

namespace png_internal {

bool HostIsLittleEndian() {
  const uint16_t one = 1;
  uint8_t first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// Deflate (RFC 1951) for images of long runs (masks), in one block with
// Huffman codes fitted to it: every row is its filter type 0 and the row's
// runs, each run a literal and copies at distance 1 (a run goes on across
// rows); a row of more than 3 runs equal to the one above is copies at
// distance row_bytes + 1. What zlib's Z_RLE finds, and
// the repeated rows besides; its cost grows with the runs and rows, not the
// pixels (a blank 640x480 mask is one literal and 1,193 copies).
class RunDeflater {
 public:
  void Literal(uint8_t v) { tokens_.push_back({v, 0}); }
  // `count` bytes equal to those `distance` back, all of them `value` when
  // count is under 3: copies of 3 to 258 bytes, the last one or two
  // literals.
  void Repeat(size_t count, int distance, uint8_t value) {
    while (count >= 3) {
      size_t n = std::min<size_t>(count, 258);
      if (count - n > 0 && count - n < 3) n = count - 3;
      tokens_.push_back({static_cast<uint16_t>(n), static_cast<uint16_t>(distance)});
      count -= n;
    }
    for (; count > 0; --count) Literal(value);
  }
  void Clear() { tokens_.clear(); }
  // The block, last of its stream, appended to *out.
  void Finish(std::vector<uint8_t>* out);

 private:
  struct Token {
    uint16_t value;     // the literal byte, or the copy's length (3..258)
    uint16_t distance;  // 0: a literal; else 1..32768
  };
  static int LengthSymbol(int n, int* extra_bits, int* extra) {
    static const int kBase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                  31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
    static const int kExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                   2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    int c = 28;
    while (kBase[c] > n) --c;
    *extra_bits = kExtra[c];
    *extra = n - kBase[c];
    return 257 + c;
  }
  static int DistanceCode(int d, int* extra_bits, int* extra) {
    static const int kBase[30] = {1,    2,    3,    4,    5,    7,    9,    13,    17,    25,
                                  33,   49,   65,   97,   129,  193,  257,  385,   513,   769,
                                  1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
    int c = 0;
    while (c + 1 < 30 && kBase[c + 1] <= d) ++c;
    *extra_bits = c < 4 ? 0 : c / 2 - 1;
    *extra = d - kBase[c];
    return c;
  }
  std::vector<Token> tokens_;
};

namespace {

// PNG's colour types (section 11.2.2) of the files written here.
constexpr int kColorGray = 0, kColorRgb = 2;

// occbench's writer: the chunks written here, the zlib stream by
// libdeflate (whole buffer) or, for masks, by RunDeflate below.

void PutBe32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v >> 24);
  p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8);
  p[3] = static_cast<uint8_t>(v);
}

uint32_t GetBe32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

// A chunk: length, type, data, CRC-32 of type and data.
void AppendChunk(std::string* out, const char* type, const uint8_t* data, size_t n) {
  const size_t at = out->size();
  out->resize(at + 12 + n);
  uint8_t* p = reinterpret_cast<uint8_t*>(out->data()) + at;
  PutBe32(p, static_cast<uint32_t>(n));
  std::memcpy(p + 4, type, 4);
  if (n > 0) std::memcpy(p + 8, data, n);
  PutBe32(p + 8 + n, static_cast<uint32_t>(libdeflate_crc32(0, p + 4, 4 + n)));
}

void ReleaseIfLarge(std::vector<uint8_t>* v) {
  if (v->capacity() > (size_t{64} << 20)) std::vector<uint8_t>().swap(*v);
}

// The filtered image (PNG section 9): each row its filter type byte, then
// the row as it is (None) or filtered byte-wise against the byte `bpp`
// before (Sub). 16-bit samples are taken big-endian from host-order storage
// when swap16.
void FilterRows(const uint8_t* pixels, int height, size_t row_bytes, int bpp, bool swap16,
                PngFilterType filter, std::vector<uint8_t>& be, uint8_t* out) {
  if (swap16) be.resize(row_bytes);
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = pixels + y * row_bytes;
    if (swap16) {  // host order (little-endian) to PNG's big-endian
      uint8_t* b = be.data();
      for (size_t i = 0; i + 1 < row_bytes; i += 2) {
        b[i] = row[i + 1];
        b[i + 1] = row[i];
      }
      row = b;
    }
    uint8_t* o = out + y * (row_bytes + 1);
    o[0] = filter;
    ++o;
    if (filter == kFilterSub) {
      const size_t n = std::min<size_t>(bpp, row_bytes);
      std::memcpy(o, row, n);
      for (size_t i = n; i < row_bytes; ++i) o[i] = static_cast<uint8_t>(row[i] - row[i - bpp]);
    } else {
      std::memcpy(o, row, row_bytes);
    }
  }
}

// Huffman code lengths of at most `limit` bits for the symbols of nonzero
// frequency (zero for the others); at least two symbols must be used. When
// the optimal code is too deep the frequencies are halved (rounding up)
// until it is not: all equal, the code is balanced.
void HuffmanLengths(const uint32_t* freq, int n, int limit, uint8_t* lengths) {
  std::vector<uint64_t> f(freq, freq + n);
  std::vector<int> symbols;
  for (int s = 0; s < n; ++s)
    if (f[s] > 0) symbols.push_back(s);
  const int m = static_cast<int>(symbols.size());
  std::fill(lengths, lengths + n, 0);
  if (m < 2) {  // not called so (EnsureTwoSymbols)
    for (int sym : symbols) lengths[sym] = 1;
    return;
  }
  std::vector<int> parent(2 * m);
  std::vector<uint8_t> depth(2 * m);
  for (;;) {
    using Node = std::pair<uint64_t, int>;  // weight, node (leaves first)
    std::priority_queue<Node, std::vector<Node>, std::greater<Node>> queue;
    for (int k = 0; k < m; ++k) queue.push({f[symbols[k]], k});
    int next = m;
    while (queue.size() > 1) {
      const Node a = queue.top();
      queue.pop();
      const Node b = queue.top();
      queue.pop();
      parent[a.second] = parent[b.second] = next;
      queue.push({a.first + b.first, next++});
    }
    const int root = next - 1;
    depth[root] = 0;
    int deepest = 0;
    for (int k = root - 1; k >= 0; --k) {  // parents are numbered after children
      depth[k] = static_cast<uint8_t>(std::min(depth[parent[k]] + 1, 255));
      if (k < m) deepest = std::max<int>(deepest, depth[k]);
    }
    if (deepest <= limit) break;
    for (int s : symbols) f[s] = (f[s] + 1) / 2;
  }
  for (int k = 0; k < m; ++k) lengths[symbols[k]] = depth[k];
}

void EnsureTwoSymbols(uint32_t* freq, int n) {
  const int used =
      static_cast<int>(std::count_if(freq, freq + n, [](uint32_t f) { return f > 0; }));
  for (int s = 0, missing = 2 - used; s < n && missing > 0; ++s) {
    if (freq[s] == 0) {
      freq[s] = 1;
      --missing;
    }
  }
}

// Canonical codes (RFC 1951 section 3.2.2), bit-reversed: deflate sends
// Huffman codes from their first bit, the bit writer from the lowest.
void CanonicalCodes(const uint8_t* lengths, int n, uint16_t* codes) {
  int count[16] = {0}, next[16] = {0};
  for (int s = 0; s < n; ++s) ++count[lengths[s]];
  count[0] = 0;
  for (int bits = 1, code = 0; bits < 16; ++bits) {
    code = (code + count[bits - 1]) << 1;
    next[bits] = code;
  }
  for (int s = 0; s < n; ++s) {
    const int len = lengths[s];
    uint32_t code = len > 0 ? next[len]++ : 0, reversed = 0;
    for (int k = 0; k < len; ++k) reversed |= ((code >> k) & 1u) << (len - 1 - k);
    codes[s] = static_cast<uint16_t>(reversed);
  }
}

class BitWriter {
 public:
  explicit BitWriter(std::vector<uint8_t>* out) : out_(out) {}
  void Bits(uint32_t bits, int n) {  // n <= 32
    acc_ |= uint64_t{bits} << nbits_;
    nbits_ += n;
    if (nbits_ >= 32) {
      const size_t at = out_->size();
      out_->resize(at + 4);
      for (int k = 0; k < 4; ++k) (*out_)[at + k] = static_cast<uint8_t>(acc_ >> (8 * k));
      acc_ >>= 32;
      nbits_ -= 32;
    }
  }
  void Flush() {
    for (; nbits_ > 0; nbits_ -= 8) {
      out_->push_back(static_cast<uint8_t>(acc_));
      acc_ >>= 8;
    }
    nbits_ = 0;
  }

 private:
  std::vector<uint8_t>* out_;
  uint64_t acc_ = 0;
  int nbits_ = 0;
};

constexpr uint64_t kAdlerMod = 65521;

// For the run of v that begins at unit byte i (unit byte k is the filter
// byte for k = 0, row[k - 1] otherwise): the first row index from i whose
// byte is not v, or row_bytes. Unit byte i + 1 is row[i] whether i is 0
// (the filter byte, v = 0) or not; the run ends before unit byte
// RunEnd + 1.
size_t RunEnd(const uint8_t* row, size_t i, size_t row_bytes, uint8_t v) {
  size_t j = i;
  if (HostIsLittleEndian()) {
    const uint64_t pattern = 0x0101010101010101ull * v;
    for (; j + 8 <= row_bytes; j += 8) {
      uint64_t w;
      std::memcpy(&w, row + j, 8);
      if (const uint64_t x = w ^ pattern; x != 0) return j + (__builtin_ctzll(x) >> 3);
    }
  }
  while (j < row_bytes && row[j] == v) ++j;
  return j;
}

// The zlib stream (RFC 1950) of 8-bit rows, filter type None, deflated by
// RunDeflater; its Adler-32 summed per run.
void RunDeflate(const uint8_t* pixels, int height, size_t row_bytes, PngScratch::Impl& s,
                std::vector<uint8_t>* out) {
  if (!s.deflater) s.deflater = std::make_unique<RunDeflater>();
  RunDeflater& deflater = *s.deflater;
  deflater.Clear();
  const size_t unit = row_bytes + 1;  // filter type byte and row
  const bool repeats = unit >= 3 && unit <= 32768;
  const uint64_t unit_mod = unit % kAdlerMod;
  uint64_t s1 = 1, s2 = 0;                 // Adler-32 of the stream so far
  uint64_t row_sum = 0, row_weighted = 0;  // the last row's, with its filter byte
  // The stream's run not yet written: `pending` more bytes of `last`.
  int last = -1;
  size_t pending = 0;
  auto flush = [&] {
    deflater.Repeat(pending, 1, static_cast<uint8_t>(last));
    pending = 0;
  };
  // The last distinct row's runs (value, length), its filter byte first.
  std::vector<std::pair<uint8_t, size_t>>& runs = s.runs;
  runs.clear();
  const uint8_t* prev = nullptr;
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = pixels + y * row_bytes;
    const bool same = prev != nullptr && std::memcmp(row, prev, row_bytes) == 0;
    if (!same) {
      // Position k (0-based) of the unit weighs unit - k in Adler's second
      // sum.
      runs.clear();
      row_sum = row_weighted = 0;
      for (size_t i = 0; i < unit;) {
        const uint8_t v = i == 0 ? 0 : row[i - 1];
        const size_t j = 1 + RunEnd(row, i, row_bytes, v);  // the run: unit bytes [i, j)
        const uint64_t n = j - i;
        runs.push_back({v, n});
        // The sum of (unit - k) over k in [i, j): n * unit - n * (i + j - 1) / 2,
        // the halving taken modulo 2 * kAdlerMod (the product is even).
        const uint64_t half = (i + j - 1) % (2 * kAdlerMod) * (n % (2 * kAdlerMod)) / 2;
        const uint64_t weights =
            ((n % kAdlerMod) * unit_mod + kAdlerMod - half % kAdlerMod) % kAdlerMod;
        row_sum = (row_sum + v * (n % kAdlerMod)) % kAdlerMod;
        row_weighted = (row_weighted + v * weights) % kAdlerMod;
        i = j;
      }
    }
    if (repeats && same && runs.size() > 3) {
      // A row of many runs that repeats the one above: copies at distance
      // unit (their extra bits cost about 3 runs' literals and copies).
      flush();
      deflater.Repeat(unit, static_cast<int>(unit), 0);
      last = row[row_bytes - 1];
    } else {
      // Its runs, the first continuing the stream's when of its byte.
      for (const auto& [v, n] : runs) {
        if (v == last) {
          pending += n;
        } else {
          if (last >= 0) flush();
          deflater.Literal(v);
          last = v;
          pending = n - 1;
        }
      }
    }
    s2 = (s2 + unit_mod * s1 + row_weighted) % kAdlerMod;
    s1 = (s1 + row_sum) % kAdlerMod;
    prev = row;
  }
  flush();
  out->clear();
  out->push_back(0x78);  // deflate, 32 KB window
  out->push_back(0x01);  // no dictionary, fastest: (0x78 * 256 + 0x01) % 31 == 0
  deflater.Finish(out);
  const size_t at = out->size();
  out->resize(at + 4);
  PutBe32(out->data() + at, static_cast<uint32_t>((s2 << 16) | s1));
}

}  // namespace

void RunDeflater::Finish(std::vector<uint8_t>* out) {
  uint32_t lit_freq[286] = {0}, dist_freq[30] = {0};
  int xb, xv;
  for (const Token& t : tokens_) {
    if (t.distance == 0) {
      ++lit_freq[t.value];
    } else {
      ++lit_freq[LengthSymbol(t.value, &xb, &xv)];
      ++dist_freq[DistanceCode(t.distance, &xb, &xv)];
    }
  }
  lit_freq[256] = 1;  // end of block
  // Two symbols at least in each code (a code of one symbol would be
  // incomplete, which inflaters refuse); an unused one costs a length.
  EnsureTwoSymbols(lit_freq, 286);
  EnsureTwoSymbols(dist_freq, 30);
  uint8_t lengths[286 + 30];
  HuffmanLengths(lit_freq, 286, 15, lengths);
  HuffmanLengths(dist_freq, 30, 15, lengths + 286);
  int hlit = 286, hdist = 30;
  while (hlit > 257 && lengths[hlit - 1] == 0) --hlit;
  while (hdist > 1 && lengths[286 + hdist - 1] == 0) --hdist;
  uint16_t lit_code[286], dist_code[30];
  CanonicalCodes(lengths, 286, lit_code);
  CanonicalCodes(lengths + 286, 30, dist_code);
  // The code lengths, run-length coded (symbols 16, 17, 18).
  std::vector<uint8_t> seq(lengths, lengths + hlit);
  seq.insert(seq.end(), lengths + 286, lengths + 286 + hdist);
  struct ClToken {
    uint8_t symbol, extra;
  };
  std::vector<ClToken> cl;
  for (size_t i = 0; i < seq.size();) {
    size_t j = i + 1;
    while (j < seq.size() && seq[j] == seq[i]) ++j;
    size_t run = j - i;
    if (seq[i] == 0) {
      while (run >= 11) {
        const size_t k = std::min<size_t>(run, 138);
        cl.push_back({18, static_cast<uint8_t>(k - 11)});
        run -= k;
      }
      if (run >= 3) {
        cl.push_back({17, static_cast<uint8_t>(run - 3)});
        run = 0;
      }
    } else {
      cl.push_back({seq[i], 0});
      --run;
      while (run >= 3) {
        const size_t k = std::min<size_t>(run, 6);
        cl.push_back({16, static_cast<uint8_t>(k - 3)});
        run -= k;
      }
    }
    for (; run > 0; --run) cl.push_back({seq[i], 0});
    i = j;
  }
  uint32_t cl_freq[19] = {0};
  for (const ClToken& t : cl) ++cl_freq[t.symbol];
  EnsureTwoSymbols(cl_freq, 19);
  uint8_t cl_len[19];
  uint16_t cl_code[19];
  HuffmanLengths(cl_freq, 19, 7, cl_len);
  CanonicalCodes(cl_len, 19, cl_code);
  static const int kOrder[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
  int hclen = 19;
  while (hclen > 4 && cl_len[kOrder[hclen - 1]] == 0) --hclen;

  BitWriter w(out);
  w.Bits(1 | (2 << 1), 3);  // BFINAL, BTYPE 10 (dynamic codes)
  w.Bits(hlit - 257, 5);
  w.Bits(hdist - 1, 5);
  w.Bits(hclen - 4, 4);
  for (int k = 0; k < hclen; ++k) w.Bits(cl_len[kOrder[k]], 3);
  static const int kClExtraBits[3] = {2, 3, 7};
  for (const ClToken& t : cl) {
    w.Bits(cl_code[t.symbol], cl_len[t.symbol]);
    if (t.symbol >= 16) w.Bits(t.extra, kClExtraBits[t.symbol - 16]);
  }
  for (const Token& t : tokens_) {
    if (t.distance == 0) {
      w.Bits(lit_code[t.value], lengths[t.value]);
      continue;
    }
    const int ls = LengthSymbol(t.value, &xb, &xv);
    w.Bits(lit_code[ls], lengths[ls]);
    if (xb > 0) w.Bits(xv, xb);
    const int dc = DistanceCode(t.distance, &xb, &xv);
    w.Bits(dist_code[dc], lengths[286 + dc]);
    if (xb > 0) w.Bits(xv, xb);
  }
  w.Bits(lit_code[256], lengths[256]);
  w.Flush();
}

void EncodeFast(const FastJob& job, PngScratch::Impl& s, std::string* out) {
  std::vector<uint8_t>& z = s.buffers[0];
  if (job.runs) {
    RunDeflate(job.pixels, job.height, job.row_bytes, s, &z);
  } else {
    std::vector<uint8_t>& filtered = s.buffers[1];
    filtered.resize((job.row_bytes + 1) * job.height);
    FilterRows(job.pixels, job.height, job.row_bytes, job.bpp,
               job.bit_depth == 16 && HostIsLittleEndian(), job.filter, s.buffers[2],
               filtered.data());
    libdeflate_compressor* c = s.Compressor(job.level);
    z.resize(libdeflate_zlib_compress_bound(c, filtered.size()));
    const size_t n =
        libdeflate_zlib_compress(c, filtered.data(), filtered.size(), z.data(), z.size());
    if (n == 0) throw Failure("PNG encoding failed: deflate output over its bound");
    z.resize(n);
    ReleaseIfLarge(&filtered);
  }
  constexpr size_t kIdatMax = size_t{1} << 30;
  out->clear();
  out->reserve(8 + 25 + z.size() + 12 * (1 + z.size() / kIdatMax) + 12);
  out->append("\x89PNG\r\n\x1a\n", 8);
  uint8_t ihdr[13];
  PutBe32(ihdr, static_cast<uint32_t>(job.width));
  PutBe32(ihdr + 4, static_cast<uint32_t>(job.height));
  ihdr[8] = static_cast<uint8_t>(job.bit_depth);
  ihdr[9] = static_cast<uint8_t>(job.color_type);
  ihdr[10] = ihdr[11] = ihdr[12] = 0;  // deflate, adaptive filtering, no interlace
  AppendChunk(out, "IHDR", ihdr, sizeof(ihdr));
  for (size_t at = 0; at < z.size(); at += kIdatMax)
    AppendChunk(out, "IDAT", z.data() + at, std::min(kIdatMax, z.size() - at));
  AppendChunk(out, "IEND", nullptr, 0);
  ReleaseIfLarge(&z);
}

namespace {

// Reading occbench's own kind of file without libpng: IHDR, IDAT...,
// IEND and nothing else, 8-bit RGB, 8-bit or 16-bit greyscale as wanted, not
// interlaced. The IDAT stream is inflated whole by libdeflate (into a buffer
// of exactly the filtered image's size) and unfiltered here. Anything else,
// and any file this path finds wrong (a CRC, the zlib stream, its Adler-32,
// its length, a filter type), goes to libpng's reader, which decides and
// words the error: the fast path never accepts a file libpng refuses, and
// refuses nothing itself.

uint8_t Paeth(uint8_t a, uint8_t b, uint8_t c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// Undoes one row's filter (PNG section 9.2) into `out`; `prev` is the row
// above, unfiltered, or null for the first row. False for an unknown type.
bool Unfilter(uint8_t type, const uint8_t* in, const uint8_t* prev, size_t n, int bpp,
              uint8_t* out) {
  const size_t b = std::min<size_t>(bpp, n);
  switch (type) {
    case 0:
      std::memcpy(out, in, n);
      return true;
    case 1:
      std::memcpy(out, in, b);
      for (size_t i = b; i < n; ++i) out[i] = static_cast<uint8_t>(in[i] + out[i - bpp]);
      return true;
    case 2:
      if (prev == nullptr) {
        std::memcpy(out, in, n);
      } else {
        for (size_t i = 0; i < n; ++i) out[i] = static_cast<uint8_t>(in[i] + prev[i]);
      }
      return true;
    case 3:
      for (size_t i = 0; i < n; ++i) {
        const int left = i >= b ? out[i - bpp] : 0, up = prev != nullptr ? prev[i] : 0;
        out[i] = static_cast<uint8_t>(in[i] + ((left + up) >> 1));
      }
      return true;
    case 4:
      for (size_t i = 0; i < n; ++i) {
        const uint8_t left = i >= b ? out[i - bpp] : 0, up = prev != nullptr ? prev[i] : 0,
                      corner = i >= b && prev != nullptr ? prev[i - bpp] : 0;
        out[i] = static_cast<uint8_t>(in[i] + Paeth(left, up, corner));
      }
      return true;
  }
  return false;
}

// Decodes into d (as DecodeRaw) when the file is of the kind above and
// whole; false, with d's buffer in any state, otherwise.
bool DecodeFastInto(const uint8_t* data, size_t size, Want want, PngScratch::Impl& s, Decoded* d) {
  // Signature (checked by the caller), then IHDR.
  if (size < 8 + 25 + 12) return false;
  const uint8_t* ihdr = data + 8;
  if (GetBe32(ihdr) != 13 || std::memcmp(ihdr + 4, "IHDR", 4) != 0) return false;
  if (GetBe32(ihdr + 21) != libdeflate_crc32(0, ihdr + 4, 17)) return false;
  const uint32_t width = GetBe32(ihdr + 8), height = GetBe32(ihdr + 12);
  const int bit_depth = ihdr[16], color_type = ihdr[17];
  if (ihdr[18] != 0 || ihdr[19] != 0 || ihdr[20] != 0) return false;  // not interlaced
  // libpng's limits as DecodeRaw sets them.
  if (width == 0 || height == 0 || width > (1u << 16) || height > (1u << 16)) return false;
  if (uint64_t{width} * height > (uint64_t{1} << 28)) return false;
  int bpp;
  if (want == Want::kRgb8 && bit_depth == 8 && color_type == kColorRgb) {
    bpp = 3;
  } else if (want == Want::kGray8 && bit_depth == 8 && color_type == kColorGray) {
    bpp = 1;
  } else if (want == Want::kGray16 && bit_depth == 16 && color_type == kColorGray) {
    bpp = 2;
  } else {
    return false;
  }
  // The chunks: IDAT... then IEND; any other goes to libpng.
  std::vector<uint8_t>& joined = s.buffers[0];
  joined.clear();
  const uint8_t* idat = nullptr;
  size_t idat_size = 0;
  for (size_t pos = 8 + 25;;) {
    if (size - pos < 12) return false;
    const uint32_t n = GetBe32(data + pos);
    if (n > 0x7fffffffu || size - pos - 12 < n) return false;
    const uint8_t* type = data + pos + 4;
    if (GetBe32(type + 4 + n) != libdeflate_crc32(0, type, 4 + size_t{n})) return false;
    if (std::memcmp(type, "IDAT", 4) == 0) {
      if (idat == nullptr) {
        idat = type + 4;
        idat_size = n;
      } else {  // several: joined (an IDAT after any other chunk went to libpng)
        if (joined.empty()) joined.assign(idat, idat + idat_size);
        joined.insert(joined.end(), type + 4, type + 4 + n);
      }
    } else if (std::memcmp(type, "IEND", 4) == 0 && n == 0 && idat != nullptr) {
      break;
    } else {
      return false;
    }
    pos += 12 + size_t{n};
  }
  if (!joined.empty()) {
    idat = joined.data();
    idat_size = joined.size();
  }
  const size_t row_bytes = size_t{width} * bpp;
  const size_t filtered_size = (row_bytes + 1) * height;
  // Deflate expands at most 1032-fold: a header promising more than its
  // data can hold allocates nothing here.
  if (filtered_size / 1032 > idat_size + 64) return false;
  std::vector<uint8_t>& filtered = s.buffers[1];
  try {
    filtered.resize(filtered_size);
    if (d->pixels16 != nullptr) {
      d->pixels16->resize(row_bytes * height / 2);
    } else {
      d->pixels->resize(row_bytes * height);
    }
  } catch (const std::bad_alloc&) {
    return false;
  }
  size_t in_used = 0, out_made = 0;
  libdeflate_decompressor* inflater = s.Decompressor();
  if (inflater == nullptr) return false;
  const libdeflate_result r = libdeflate_zlib_decompress_ex(
      inflater, idat, idat_size, filtered.data(), filtered_size, &in_used, &out_made);
  if (r != LIBDEFLATE_SUCCESS || in_used != idat_size || out_made != filtered_size) return false;
  uint8_t* base =
      d->pixels16 != nullptr ? reinterpret_cast<uint8_t*>(d->pixels16->data()) : d->pixels->data();
  for (uint32_t y = 0; y < height; ++y) {
    const uint8_t* in = filtered.data() + y * (row_bytes + 1);
    uint8_t* out = base + y * row_bytes;
    if (!Unfilter(in[0], in + 1, y > 0 ? out - row_bytes : nullptr, row_bytes, bpp, out)) {
      return false;
    }
  }
  if (bpp == 2 && HostIsLittleEndian()) {
    for (size_t i = 0; i + 1 < row_bytes * height; i += 2) std::swap(base[i], base[i + 1]);
  }
  if (d->rows_needed >= 0 && static_cast<uint32_t>(d->rows_needed) < height) {
    std::memset(base + d->rows_needed * row_bytes, 0, (height - d->rows_needed) * row_bytes);
  }
  d->width = static_cast<int>(width);
  d->height = static_cast<int>(height);
  return true;
}

// DecodeFastInto, its scratch buffers not kept past 64 MB whatever the
// outcome.
}  // namespace

bool DecodeFast(const uint8_t* data, size_t size, Want want, PngScratch::Impl& s, Decoded* d) {
  const bool ok = DecodeFastInto(data, size, want, s, d);
  ReleaseIfLarge(&s.buffers[0]);
  ReleaseIfLarge(&s.buffers[1]);
  return ok;
}

}  // namespace png_internal

PngScratch::Impl::Impl() = default;

PngScratch::Impl::~Impl() {
  for (libdeflate_compressor* c : compressors)
    if (c != nullptr) libdeflate_free_compressor(c);
  if (decompressor != nullptr) libdeflate_free_decompressor(decompressor);
}

libdeflate_compressor* PngScratch::Impl::Compressor(int level) {
  libdeflate_compressor*& c = compressors[level];
  if (c == nullptr) c = libdeflate_alloc_compressor(level);
  if (c == nullptr) throw Failure("PNG encoding failed: out of memory");
  return c;
}

libdeflate_decompressor* PngScratch::Impl::Decompressor() {
  if (decompressor == nullptr) decompressor = libdeflate_alloc_decompressor();
  return decompressor;
}

}  // namespace occ
