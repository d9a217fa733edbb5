#include "detector/cnn/cnn_calibrate.h"

#include "dataset/manifest.h"
#include "detector/cnn/cnn_infer.h"
#include "detector/cnn/cnn_net.h"
#include "util/error.h"

namespace occ::cnn {

CnnCalibrateSummary CalibrateCnn(const CnnCalibrateOptions& o) {
  if (o.data.empty()) {
    throw BadInput("", "--data", "expected at least one validation dataset");
  }
  if (o.out.empty()) throw BadInput("", "--out", "expected a model file");
  if (!(o.coverage >= 0.05 && o.coverage <= 0.99)) {
    throw BadInput("", "--coverage", "expected a share in [0.05, 0.99]");
  }
  if (!o.fit) throw Failure("CalibrateCnn: no fit given");
  EllipseNet net = o.model.empty() ? DefaultCnnModel() : ReadCnnModel(o.model);
  net->eval();
  SetTorchThreads(1);  // images in parallel instead (DetectDataset)
  CnnDetectOptions d;
  d.threads = o.threads;
  d.uncalibrated = true;
  d.flip_test = o.flip_test;
  CnnCalibrateSummary summary;
  std::vector<std::pair<std::filesystem::path, std::vector<Detection>>> sets;
  Json data = Json::array();
  for (const std::filesystem::path& dir : o.data) {
    int images = 0;
    sets.emplace_back(dir, DetectDataset(net, dir, d, &images));
    summary.images += images;
    summary.detections += static_cast<int>(sets.back().second.size());
    data.push_back(
        {{"path", dir.filename().string()}, {"dataset", DatasetHash(dir)}, {"images", images}});
  }
  Json calibration = o.fit(sets, o.coverage);
  calibration["data"] = data;
  calibration["flip_test"] = d.flip_test;  // how the detections were made
  calibration["command"] = o.command;
  net->config.sigma_scale = ParseSigmaScale(calibration, net->config.categories, o.out.string());
  net->config.calibration = calibration;
  WriteCnnModel(o.out, net);
  summary.calibration = calibration;
  return summary;
}

}  // namespace occ::cnn
