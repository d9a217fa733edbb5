// Estimator time against views and objects (issue 17, point 4), not in ctest; perf/scaling.sh
// runs it. The estimation alone, on the synthetic noisy tracks of
// tests/estimator/estimator_benchmark.cc (tests/estimator/synthetic.h: a random ellipsoid seen
// from a ring of cameras, oracle-noise offsets and sigmas), without reading a dataset:
//   views:   Estimate() of one object in V views, V in 10 ... 1000 (median of R calls);
//   objects: EstimateAll() of N objects in 20 views each on 2 threads, N in 10 ... 1000.
//
//   estimator_scaling_benchmark [--repeats R]
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "estimator/estimator.h"
#include "tests/estimator/synthetic.h"

namespace occ {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double ProcessCpuMs() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * t.tv_sec + 1e-6 * t.tv_nsec;
}

template <typename Fn>
void Time(int repeats, Fn&& fn, double* wall_ms, double* cpu_ms) {
  std::vector<double> w, c;
  for (int k = 0; k < repeats; ++k) {
    const double c0 = ProcessCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const auto t1 = std::chrono::steady_clock::now();
    w.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    c.push_back(ProcessCpuMs() - c0);
  }
  *wall_ms = Median(w);
  *cpu_ms = Median(c);
}

int Main(int argc, char** argv) {
  int repeats = 7;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--repeats") repeats = std::max(1, std::atoi(argv[i + 1]));
  }
  const EstimationMethod methods[] = {EstimationMethod::kEVar, EstimationMethod::kEVarKl};
  std::printf(
      "| method | views | wall ms | CPU ms | CPU us / view | ok |\n|---|---|---|---|---|---|\n");
  for (const EstimationMethod m : methods) {
    for (const int v : {10, 30, 100, 300, 1000}) {
      const Track t = test::NoisyTrack(1, v);
      bool ok = true;
      double wall = 0, cpu = 0;
      Time(
          repeats, [&] { ok = Estimate(m, t).ok; }, &wall, &cpu);
      std::printf("| %s | %d | %.3f | %.3f | %.2f | %s |\n", ToString(m), v, wall, cpu,
                  1e3 * cpu / v, ok ? "yes" : "no");
      std::fflush(stdout);
    }
  }
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
  std::printf(
      "\n| method | objects (20 views each, 2 threads) | wall ms | CPU ms | CPU ms / object "
      "| ok |\n|---|---|---|---|---|---|\n");
  for (const EstimationMethod m : methods) {
    for (const int n : {10, 100, 1000}) {
      std::vector<Track> tracks;
      for (int i = 0; i < n; ++i) tracks.push_back(test::NoisyTrack(100 + i, 20));
      int ok = 0;
      double wall = 0, cpu = 0;
      Time(
          std::max(1, repeats / (n >= 1000 ? 3 : 1)),
          [&] {
            ok = 0;
            for (const EstimateOutcome& o : EstimateAll(m, tracks)) ok += o.ok;
          },
          &wall, &cpu);
      std::printf("| %s | %d | %.2f | %.2f | %.3f | %d of %d |\n", ToString(m), n, wall, cpu,
                  cpu / n, ok, n);
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace
}  // namespace occ

int main(int argc, char** argv) { return occ::Main(argc, argv); }
