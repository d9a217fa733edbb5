#include "generator/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace occ {

bool ProgressWanted() {
  const char* ci = std::getenv("CI");
  return isatty(STDERR_FILENO) && (ci == nullptr || *ci == '\0');
}

Progress::Progress(bool enabled, int total, std::string what)
    : enabled_(enabled), total_(total), what_(std::move(what)) {
  start_ = last_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { Finish(); }

void Progress::Add(int n) {
  done_ += n;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ > std::chrono::milliseconds(200)) {
    last_ = now;
    Print(false);
  }
}

void Progress::Finish() {
  if (!enabled_) return;
  Print(true);
  enabled_ = false;
}

void Progress::Print(bool final) {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = s > 0 ? done_ / s : 0;
  const double left = rate > 0 && total_ > done_ ? (total_ - done_) / rate : 0;
  std::fprintf(stderr, "\r%s: %d/%d images, %.1f img/s, %.0f s left   %s", what_.c_str(), done_,
               total_, rate, left, final ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace occ
