// hfcore/parallel.h: every index once, on any number of threads (the encoder's files must not
// depend on the thread count).
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "hfcore/parallel.h"

namespace {

TEST(Parallel, ParallelForVisitsEveryIndexOnceForAnySizeAndThreadCount) {
  for (size_t n : {0u, 1u, 7u, 100u, 257u, 5000u}) {
    for (int threads : {1, 2, 3, 8}) {
      std::vector<std::atomic<int>> visits(n);
      hf::ParallelFor(n, threads, [&](size_t i) { visits[i].fetch_add(1); });
      for (size_t i = 0; i < n; ++i) ASSERT_EQ(visits[i].load(), 1) << n << " " << threads;
    }
  }
}

TEST(Parallel, LargestFirstVisitsEveryIndexOnceAndStartsWithTheLargest) {
  const std::vector<size_t> cost = {3, 90, 7, 90, 1, 40, 0, 12};
  for (int threads : {1, 2, 4}) {
    std::vector<std::atomic<int>> visits(cost.size());
    hf::ParallelForLargestFirst(
        cost.size(), threads, [&](size_t i) { return cost[i]; },
        [&](size_t i) { visits[i].fetch_add(1); });
    for (size_t i = 0; i < cost.size(); ++i) ASSERT_EQ(visits[i].load(), 1) << threads;
  }
  // On one thread the order is the cost's, ties by index.
  std::vector<size_t> order;
  hf::ParallelForLargestFirst(
      cost.size(), 1, [&](size_t i) { return cost[i]; }, [&](size_t i) { order.push_back(i); });
  EXPECT_EQ(order, (std::vector<size_t>{1, 3, 5, 7, 2, 0, 4, 6}));
}

}  // namespace
