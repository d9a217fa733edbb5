// A progress line on a terminal: images done, images per second, time left.
// Silent unless enabled and stderr is a terminal (never in CI logs).
#pragma once

#include <chrono>
#include <string>

namespace occ {

class Progress {
 public:
  Progress(bool enabled, int total, std::string what);
  ~Progress();
  void Add(int n = 1);
  void SetTotal(int total) { total_ = total; }
  void Finish();

 private:
  void Print(bool final);
  bool enabled_;
  int total_, done_ = 0;
  std::string what_;
  std::chrono::steady_clock::time_point start_, last_;
};

// True when stderr is a terminal and CI is not set.
bool ProgressWanted();

}  // namespace occ
