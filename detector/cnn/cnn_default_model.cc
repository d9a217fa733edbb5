// The bundled ellipse-cnn model, compiled into the library with the
// assembler's .incbin when detector/models/ellipse_cnn_default.pt exists at
// configure time (OCC_CNN_DEFAULT_MODEL holds its path), so that the
// executable carries it wherever it is installed.
#include "detector/cnn/cnn_net.h"
#include "util/error.h"

#ifdef OCC_CNN_DEFAULT_MODEL
extern "C" {
extern const char occ_cnn_default_model_begin[];
extern const char occ_cnn_default_model_end[];
}
asm(".section .rodata\n"
    ".balign 64\n"
    ".global occ_cnn_default_model_begin\n"
    "occ_cnn_default_model_begin:\n"
    ".incbin \"" OCC_CNN_DEFAULT_MODEL
    "\"\n"
    ".global occ_cnn_default_model_end\n"
    "occ_cnn_default_model_end:\n"
    ".previous\n");
#endif

namespace occ::cnn {

bool HasDefaultCnnModel() {
#ifdef OCC_CNN_DEFAULT_MODEL
  return true;
#else
  return false;
#endif
}

EllipseNet DefaultCnnModel() {
#ifdef OCC_CNN_DEFAULT_MODEL
  const std::string bytes(occ_cnn_default_model_begin, occ_cnn_default_model_end);
  return LoadCnnModelBytes(bytes, "bundled ellipse-cnn model");
#else
  throw BadInput("", "--model",
                 "this build has no bundled ellipse-cnn model "
                 "(detector/models/ellipse_cnn_default.pt); pass --model FILE");
#endif
}

}  // namespace occ::cnn
