// The executable's side of ellipse-cnn (see cnn_api.h): the functions of
// cnn_detect.h, cnn_train.h and cnn_calibrate.h, forwarded to libocc_cnn.so, loaded on first
// use. Linked into the executable and the perf harness instead of
// occ_detector_cnn; torch-free.
#include <dlfcn.h>

#include <string>

#include "detector/cnn/cnn_api.h"
#include "util/error.h"
#include "util/module.h"

namespace occ::cnn {
namespace {

const CnnApi& Api() {
  static const CnnApi* api = [] {
    std::string error;
    void* handle = OpenModule(OCC_CNN_MODULE_FILE, OCC_CNN_MODULE, &error);
    if (!handle) {
      throw BadInput(OCC_CNN_MODULE_FILE, "", "ellipse-cnn needs its module (libtorch): " + error);
    }
    using Entry = const CnnApi* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, "occ_cnn_api"));
    const CnnApi* a = entry ? entry() : nullptr;
    if (!a || a->version != kCnnApiVersion || a->sizes != CnnApiSizes()) {
      throw BadInput(OCC_CNN_MODULE_FILE, "",
                     "the ellipse-cnn module loaded is of another build of "
                     "occbench (its entry occ_cnn_api is missing or differs); "
                     "rebuild or reinstall both together");
    }
    return a;  // the handle stays open for the life of the process
  }();
  return *api;
}

}  // namespace

bool HasDefaultCnnModel() { return Api().has_default_model(); }

DetectionsFile RunCnnDetector(const std::filesystem::path& dir, const CnnDetectOptions& options,
                              CnnDetectSummary* summary) {
  return Api().run_detector(dir, options, summary);
}

CnnTrainSummary TrainCnn(const CnnTrainOptions& options) { return Api().train(options); }

CnnCalibrateSummary CalibrateCnn(const CnnCalibrateOptions& options) {
  return Api().calibrate(options);
}

}  // namespace occ::cnn
