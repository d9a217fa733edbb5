// The OpenImageIO reader module (see image_oiio.h).
#include "renderer/image_oiio.h"

#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

int Fail(const std::string& message, char* error, size_t error_size) {
  if (error_size > 0) {
    std::strncpy(error, message.c_str(), error_size - 1);
    error[error_size - 1] = '\0';
  }
  return 0;
}

}  // namespace

extern "C" int occ_oiio_read(const char* path, int* width, int* height, int* nch, int* is_float,
                             float** pixels, char* error, size_t error_size) {
  *pixels = nullptr;
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string e = OIIO::geterror();
    return Fail(e.empty() ? "OpenImageIO cannot open it" : e, error, error_size);
  }
  const OIIO::ImageSpec spec = in->spec();
  const int w = spec.width, h = spec.height, c = spec.nchannels;
  if (w <= 0 || h <= 0 || c <= 0 || static_cast<int64_t>(w) * h * c > (int64_t{1} << 28))
    return Fail("unsupported image size", error, error_size);
  const size_t n = static_cast<size_t>(w) * h * c;
  float* data = static_cast<float*>(std::malloc(n * sizeof(float)));
  if (!data) return Fail("out of memory", error, error_size);
  if (!in->read_image(0, 0, 0, c, OIIO::TypeDesc::FLOAT, data)) {
    std::free(data);
    return Fail(in->geterror(), error, error_size);
  }
  in->close();
  const auto base = static_cast<OIIO::TypeDesc::BASETYPE>(spec.format.basetype);
  *is_float = base == OIIO::TypeDesc::FLOAT || base == OIIO::TypeDesc::HALF ||
              base == OIIO::TypeDesc::DOUBLE;
  *width = w;
  *height = h;
  *nch = c;
  *pixels = data;
  return 1;
}

extern "C" void occ_oiio_free(float* pixels) { std::free(pixels); }
