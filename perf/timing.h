// Timing helpers for the perf harness: median of repeated runs.
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace occ {

// The median of v (the upper one for an even count); v must not be empty.
inline double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Runs fn `repeats` times (after one warm-up) and returns the median
// wall-clock time in milliseconds.
template <typename Fn>
double MedianMs(int repeats, Fn&& fn) {
  fn();
  std::vector<double> ms;
  for (int i = 0; i < std::max(1, repeats); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

}  // namespace occ
