// Detector throughput on a dataset (a benchmark program, not a test; STYLE):
//   detector_benchmark DATASET [THREADS]
// prints one figure per line, "name: value unit", as the perf harness does:
// per method the instances per second of RunDetector (masks read from disk
// included, annotations excluded), the median of 3 runs. bbox is nearly all
// reading, so ellipse-unc minus bbox is the cost of the fit and the model.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "detector/detect.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: detector_benchmark DATASET [THREADS]\n");
    return 2;
  }
  occ::DetectOptions o;
  o.threads = argc > 2 ? std::atoi(argv[2]) : 2;
  for (occ::Method m : {occ::Method::kBbox, occ::Method::kMaskfit, occ::Method::kEllipseUnc}) {
    o.method = m;
    std::vector<double> rates;
    occ::DetectSummary s;
    for (int r = 0; r < 3; ++r) {
      occ::RunDetector(argv[1], o, &s);
      rates.push_back(s.instances / s.seconds);
    }
    std::sort(rates.begin(), rates.end());
    const char* name = occ::MethodName(m);
    std::printf("detect_%s_threads: %d count\n", name, o.threads);
    std::printf("detect_%s_instances: %d count\n", name, s.instances);
    std::printf("detect_%s_images: %d count\n", name, s.images);
    std::printf("detect_%s_rate: %.1f instances/s\n", name, rates[1]);
  }
  return 0;
}
