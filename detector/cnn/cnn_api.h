// The boundary between the executable and the ellipse-cnn module.
//
// libtorch costs every process that links it about 0.8 s of static
// initialisation before main, so the torch code (occ_detector_cnn) is built
// into a module, libocc_cnn.so, that the executable loads with dlopen only
// when ellipse-cnn runs (detector/cnn/cnn_loader.cc; found as
// util/module.h says). The module exports one C function returning this
// table; both sides are built from one tree, and the version and the sizes
// of the types that cross the boundary are checked so that a module of
// another build is refused rather than called.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>

#include "detector/cnn/cnn_calibrate.h"
#include "detector/cnn/cnn_detect.h"
#include "detector/cnn/cnn_train.h"

namespace occ::cnn {

inline constexpr int kCnnApiVersion = 2;

inline constexpr std::array<size_t, 8> CnnApiSizes() {
  return {sizeof(CnnDetectOptions),    sizeof(CnnDetectSummary),
          sizeof(CnnTrainOptions),     sizeof(CnnTrainSummary),
          sizeof(CnnCalibrateOptions), sizeof(CnnCalibrateSummary),
          sizeof(DetectionsFile),      sizeof(Detection)};
}

struct CnnApi {
  int version;
  std::array<size_t, 8> sizes;
  bool (*has_default_model)();
  DetectionsFile (*run_detector)(const std::filesystem::path& dir, const CnnDetectOptions& options,
                                 CnnDetectSummary* summary);
  CnnTrainSummary (*train)(const CnnTrainOptions& options);
  CnnCalibrateSummary (*calibrate)(const CnnCalibrateOptions& options);
};

}  // namespace occ::cnn

extern "C" const occ::cnn::CnnApi* occ_cnn_api();
