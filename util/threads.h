// The one thread policy. Every verb takes --threads T: T > 0 is at most T
// threads, 0 (the default) every core this process may run on (its CPU
// affinity, as TBB counts them). A module's entry point (Generate, RunDetector,
// RunEstimator, AnnotateBop, ...) resolves the option once with ResolveThreads
// and holds a ThreadLimit for the duration of the call; nothing below it sets
// a thread count of its own. Scratch memory is the caller's (one buffer per
// task or per thread, passed in), never a function-static thread_local.
#pragma once

#include <tbb/global_control.h>

namespace occ {

// The thread count that `threads` stands for (>= 1).
int ResolveThreads(int threads);

// At most ResolveThreads(threads) threads in TBB's parallel algorithms while
// this object lives.
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  int threads() const { return threads_; }

 private:
  int threads_;
  tbb::global_control control_;
};

}  // namespace occ
