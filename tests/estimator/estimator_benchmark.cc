// Estimator timings (a benchmark program, not a test; STYLE). Targets of
// issue 5: evar-kl for one object seen in 100 views <= 5 ms; a whole cups
// scene (19 objects, 60 views) <= 1 s on 2 cores. The tracks are synthetic
// (tests/estimator/synthetic.h) with noisy offsets, so the solver iterates
// as on real detections.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "estimator/estimator.h"
#include "tests/estimator/synthetic.h"

namespace occ {
namespace {

void OneObject(benchmark::State& state, EstimationMethod m) {
  const Track t = test::NoisyTrack(1, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    EstimateOutcome out = Estimate(m, t);
    benchmark::DoNotOptimize(out);
    if (!out.ok) state.SkipWithError(out.reason.c_str());
  }
}

void Scene(benchmark::State& state, EstimationMethod m) {
  std::vector<Track> tracks;
  for (int i = 0; i < 19; ++i) tracks.push_back(test::NoisyTrack(100 + i, 60));
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism,
                         static_cast<size_t>(state.range(0)));
  for (auto _ : state) {
    std::vector<EstimateOutcome> out = EstimateAll(m, tracks);
    benchmark::DoNotOptimize(out);
  }
}

#define OCC_METHOD_BENCH(name, method)                                              \
  void BM_OneObject_##name(benchmark::State& s) { OneObject(s, method); }           \
  BENCHMARK(BM_OneObject_##name)->Arg(100)->Arg(25)->Unit(benchmark::kMillisecond); \
  void BM_CupsScene_##name(benchmark::State& s) { Scene(s, method); }               \
  BENCHMARK(BM_CupsScene_##name)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

OCC_METHOD_BENCH(EvarKl, EstimationMethod::kEVarKl)
OCC_METHOD_BENCH(EVar, EstimationMethod::kEVar)
OCC_METHOD_BENCH(EllipsePlus, EstimationMethod::kEllipsePlus)
OCC_METHOD_BENCH(BboxPlus, EstimationMethod::kBboxPlus)

}  // namespace
}  // namespace occ

BENCHMARK_MAIN();
