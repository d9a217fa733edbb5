// The C interface of the OpenImageIO reader module (libocc_image_oiio.so).
//
// OpenImageIO pulls in about 250 shared libraries (FFmpeg, OpenCV, OpenVDB,
// DCMTK, ...) whose relocation costs every process about half a second of
// CPU at start-up, although most occbench runs never read an image through
// it. The reader therefore lives in a module that image.cc loads with dlopen
// on the first texture or background image, so only runs that read one pay.
#pragma once

#include <cstddef>

extern "C" {

// Reads the image at path as 32-bit float pixels, nch channels interleaved,
// row-major from the top row. *is_float: 1 when the file stores floating
// point (linear) values, 0 for integer (display-encoded) ones. Returns 1 on
// success (free *pixels with occ_oiio_free), 0 on failure with a message in
// error (at most error_size bytes, NUL-terminated).
int occ_oiio_read(const char* path, int* width, int* height, int* nch, int* is_float,
                  float** pixels, char* error, size_t error_size);
void occ_oiio_free(float* pixels);

}  // extern "C"
