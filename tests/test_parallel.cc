// hfcore/parallel.h: every index once, on any number of threads (the encoder's files must not
// depend on the thread count).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <thread>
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

TEST(Parallel, RunSideBySideRunsBothAndWaitsForTheFirst) {
  // One thread (as in the WebAssembly build): first, then second, in this order.
  std::vector<int> order;
  hf::RunSideBySide(1, [&] { order.push_back(1); }, [&] { order.push_back(2); });
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
  // Two: both have run when it returns, the first on a thread of its own.
  for (int round = 0; round < 20; ++round) {
    std::atomic<int> first{0}, second{0};
    hf::RunSideBySide(2, [&] { first = 1; }, [&] { second = 1; });
    ASSERT_EQ(first.load() + second.load(), 2);
  }
  // An exception of the second comes out once the first has finished.
  std::atomic<bool> first_done{false};
  EXPECT_THROW(hf::RunSideBySide(
                   2,
                   [&] {
                     std::this_thread::sleep_for(std::chrono::milliseconds(20));
                     first_done = true;
                   },
                   [] { throw std::runtime_error("second"); }),
               std::runtime_error);
  EXPECT_TRUE(first_done.load());
}

TEST(Parallel, ParallelSortIsStdSortOnAnyThreadCount) {
  // Above the serial size, with many repeated keys (told apart by the second member, as the
  // orientation's edges are by their ends), already sorted, reversed and all equal.
  struct Item {
    float key;
    uint32_t id;
    bool operator==(const Item &o) const { return key == o.key && id == o.id; }
  };
  auto less = [](const Item &a, const Item &b) { return a.key < b.key || (a.key == b.key && a.id < b.id); };
  std::mt19937 rng(11);
  const size_t n = 300000;
  std::vector<std::vector<Item>> inputs(4, std::vector<Item>(n));
  for (size_t i = 0; i < n; ++i) {
    const uint32_t id = static_cast<uint32_t>(i);
    inputs[0][i] = {static_cast<float>(rng() % 1000), id};
    inputs[1][i] = {static_cast<float>(i), id};
    inputs[2][i] = {static_cast<float>(n - i), id};
    inputs[3][i] = {1.0f, static_cast<uint32_t>(n - i)};
  }
  for (const std::vector<Item> &input : inputs) {
    std::vector<Item> expected = input;
    std::sort(expected.begin(), expected.end(), less);
    for (int threads : {1, 2, 3, 8}) {
      std::vector<Item> sorted = input;
      hf::ParallelSort(sorted.begin(), sorted.end(), less, threads);
      ASSERT_TRUE(sorted == expected) << threads;
    }
  }
  std::vector<uint64_t> small = {5, 3, 3, 9, 1};  // below the serial size; duplicates
  hf::ParallelSort(small.begin(), small.end(), std::less<uint64_t>(), 2);
  EXPECT_EQ(small, (std::vector<uint64_t>{1, 3, 3, 5, 9}));
}

}  // namespace
