#include "util/threads.h"

#include <tbb/task_arena.h>

namespace occ {

int ResolveThreads(int threads) {
  if (threads > 0) return threads;
  const int cores = tbb::this_task_arena::max_concurrency();
  return cores > 0 ? cores : 1;
}

ThreadLimit::ThreadLimit(int threads)
    : threads_(ResolveThreads(threads)),
      control_(tbb::global_control::max_allowed_parallelism, threads_) {}

}  // namespace occ
