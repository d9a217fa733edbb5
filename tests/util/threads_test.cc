// The thread policy: --threads T is at most T threads in TBB's algorithms
// while a ThreadLimit lives; 0 is every core the process may use.
#include "util/threads.h"

#include <gtest/gtest.h>
#include <sched.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace occ {
namespace {

// The cores this process may run on, from its affinity mask (not TBB).
int AffinityCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return -1;
  return CPU_COUNT(&set);
}

TEST(Threads, ZeroIsEveryCoreOfTheAffinityMaskAndTIsT) {
  EXPECT_EQ(ResolveThreads(0), AffinityCores());
  EXPECT_EQ(ResolveThreads(-3), AffinityCores());
  EXPECT_EQ(ResolveThreads(1), 1);
  EXPECT_EQ(ResolveThreads(7), 7);  // more than the cores: as asked
}

// How many threads run the body of a parallel loop at once, at most.
int MostAtOnce() {
  std::atomic<int> now{0}, most{0};
  tbb::parallel_for(0, 64, [&](int) {
    const int n = ++now;
    int m = most.load();
    while (n > m && !most.compare_exchange_weak(m, n)) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    --now;
  });
  return most.load();
}

TEST(Threads, ALimitHoldsWhileItLivesAndEndsWithIt) {
  const size_t before =
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  {
    const ThreadLimit one(1);
    EXPECT_EQ(one.threads(), 1);
    EXPECT_EQ(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism), 1u);
    EXPECT_EQ(MostAtOnce(), 1);
  }
  EXPECT_EQ(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism),
            before);
  const ThreadLimit all(0);
  EXPECT_EQ(all.threads(), AffinityCores());
  EXPECT_LE(MostAtOnce(), AffinityCores());
}

}  // namespace
}  // namespace occ
