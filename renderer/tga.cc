#include "renderer/tga.h"

#include <algorithm>
#include <cstring>
#include <utility>

namespace occ {
namespace render {
namespace {

inline int U16(const uint8_t* p) { return p[0] | (p[1] << 8); }

}  // namespace

bool TgaHeaderIsDecodable(const uint8_t* h) {
  const int colour_map_type = h[1], type = h[2];
  const int map_length = U16(h + 5), map_entry_bits = h[7];
  const int width = U16(h + 12), height = U16(h + 14);
  const int depth = h[16], descriptor = h[17];
  if (colour_map_type != 0 || map_length != 0 || map_entry_bits != 0) return false;
  const bool grey = type == 3 || type == 11;
  if (!(type == 2 || type == 10 || grey)) return false;
  if (depth != (grey ? 8 : 24)) return false;
  // Bits 0-3: alpha bits; 4: right-to-left; 5: top-down; 6-7: interleave.
  if ((descriptor & ~0x20) != 0) return false;
  if (width <= 0 || height <= 0) return false;
  return static_cast<size_t>(width) * height * (grey ? 1 : 3) <= (size_t{1} << 28);
}

bool DecodeTga(const uint8_t* data, size_t size, Image8* out) {
  // The header (Truevision TGA 2.0, "Header").
  if (data == nullptr || size < kTgaHeader || !TgaHeaderIsDecodable(data)) return false;
  const int id_length = data[0], type = data[2];
  const int width = U16(data + 12), height = U16(data + 14);
  const bool rle = type == 10 || type == 11;
  const bool grey = type == 3 || type == 11;
  const bool top_down = (data[17] & 0x20) != 0;
  const int channels = grey ? 1 : 3;
  const size_t pixels = static_cast<size_t>(width) * height;

  size_t at = kTgaHeader + id_length;
  if (at > size) return false;
  // Pixels in file order (BGR or grey, rows as stored), then reordered in
  // place.
  std::vector<uint8_t>& px = out->data;
  px.resize(pixels * channels);
  if (!rle) {
    if (size - at < px.size()) return false;
    std::memcpy(px.data(), data + at, px.size());
  } else {
    // Packets: a header byte (bit 7: run; bits 0-6: count - 1), then one
    // pixel (a run) or count pixels (raw). Packets may cross rows, as
    // writers produce them; one that runs past the last pixel is damage.
    size_t done = 0;
    while (done < pixels) {
      if (at >= size) return false;
      const int h = data[at++];
      const size_t count = static_cast<size_t>(h & 0x7f) + 1;
      if (count > pixels - done) return false;
      uint8_t* dst = px.data() + done * channels;
      if (h & 0x80) {
        if (size - at < static_cast<size_t>(channels)) return false;
        for (size_t i = 0; i < count; ++i) std::memcpy(dst + i * channels, data + at, channels);
        at += channels;
      } else {
        const size_t bytes = count * channels;
        if (size - at < bytes) return false;
        std::memcpy(dst, data + at, bytes);
        at += bytes;
      }
      done += count;
    }
  }
  out->width = width;
  out->height = height;
  out->channels = channels;
  const size_t row_bytes = static_cast<size_t>(width) * channels;
  if (!top_down) {
    for (int y = 0; y < height / 2; ++y)
      std::swap_ranges(px.begin() + y * row_bytes, px.begin() + (y + 1) * row_bytes,
                       px.end() - (y + 1) * row_bytes);
  }
  if (!grey) {
    for (size_t i = 0; i < px.size(); i += 3) std::swap(px[i], px[i + 2]);  // BGR to RGB
  }
  return true;
}

}  // namespace render
}  // namespace occ
