#include "detector/train_detector.h"

#include <cmath>

#include "dataset/json_util.h"
#include "dataset/manifest.h"
#include "detector/detect.h"
#include "detector/unc_model.h"

namespace occ {

TrainDetectorSummary TrainUncDetector(const TrainDetectorOptions& o) {
  std::vector<std::vector<TrainingSample>> sets;
  Json datasets = Json::array();
  size_t total = 0;
  for (const std::filesystem::path& d : o.data) {
    sets.push_back(CollectTrainingSamples(d, o.threads));
    const std::vector<TrainingSample>& s = sets.back();
    total += s.size();
    datasets.push_back(
        {{"path", d.string()}, {"dataset", DatasetHash(d)}, {"instances", s.size()}});
  }
  // Each dataset weighs the same in the loss, however many instances it has.
  std::vector<TrainingSample> samples;
  for (std::vector<TrainingSample>& s : sets) {
    for (TrainingSample& t : s) {
      t.weight = double(total) / (sets.size() * s.size());
      samples.push_back(t);
    }
  }
  UncModel m = TrainUncModel(samples);
  m.training["balance"] = "each dataset weighs the same";
  m.training["datasets"] = datasets;
  m.training["command"] = o.command;
  WriteModel(o.out, m);
  std::array<int, 6> inside{};
  for (const TrainingSample& t : samples) {
    const UncPrediction p = PredictUnc(m, t.features, t.fit);
    const auto e = OffsetErrors(t.gt, p.offsets);
    for (int j = 0; j < 6; ++j) inside[j] += std::abs(e[j]) <= p.sigma[j];
  }
  TrainDetectorSummary summary;
  summary.instances = samples.size();
  for (int j = 0; j < 6; ++j) {
    summary.within_one_sigma[j] = double(inside[j]) / samples.size();
  }
  return summary;
}

}  // namespace occ
