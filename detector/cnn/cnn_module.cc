// The entry of libocc_cnn.so (see cnn_api.h): the table of the module's
// functions, which are occ_detector_cnn's own.
#include "detector/cnn/cnn_api.h"

extern "C" __attribute__((visibility("default"))) const occ::cnn::CnnApi* occ_cnn_api() {
  static const occ::cnn::CnnApi api = {occ::cnn::kCnnApiVersion,      occ::cnn::CnnApiSizes(),
                                       &occ::cnn::HasDefaultCnnModel, &occ::cnn::RunCnnDetector,
                                       &occ::cnn::TrainCnn,           &occ::cnn::CalibrateCnn};
  return &api;
}
