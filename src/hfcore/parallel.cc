#include "hfcore/parallel.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace hf {

int ResolveThreadCount(int requested) {
#if defined(__EMSCRIPTEN__) && !defined(__EMSCRIPTEN_PTHREADS__)
  (void)requested;
  return 1;  // a WebAssembly build without pthreads cannot start threads
#endif
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

void RunSideBySide(int threads, const std::function<void()> &first,
                   const std::function<void()> &second) {
  if (ResolveThreadCount(threads) <= 1) {
    first();
    second();
    return;
  }
  std::thread side(first);
  try {
    second();
  } catch (...) {
    side.join();
    throw;
  }
  side.join();
}

void ParallelForRange(size_t n, int threads, size_t grain,
                      const std::function<void(size_t, size_t)> &body) {
  if (n == 0) return;
  grain = std::max<size_t>(grain, 1);
  const size_t chunks = (n + grain - 1) / grain;
  const size_t workers = std::min<size_t>(static_cast<size_t>(ResolveThreadCount(threads)), chunks);
  if (workers <= 1) {
    body(0, n);
    return;
  }
  std::atomic<size_t> next{0};
  auto run = [&]() {
    for (;;) {
      const size_t c = next.fetch_add(1);
      if (c >= chunks) return;
      const size_t begin = c * grain;
      body(begin, std::min(n, begin + grain));
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (size_t t = 1; t < workers; ++t) pool.emplace_back(run);
  run();
  for (std::thread &t : pool) t.join();
}

void ParallelFor(size_t n, int threads, const std::function<void(size_t)> &body) {
  // Runs of up to 256 indices, at least eight per thread: a loop over a hundred blocks of
  // points (dragon's 437 k in 4096s) was one run, on one thread.
  const size_t workers = static_cast<size_t>(ResolveThreadCount(threads));
  const size_t grain = std::min<size_t>(256, std::max<size_t>(1, n / (8 * workers)));
  ParallelForRange(n, threads, grain, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) body(i);
  });
}

void ParallelForLargestFirst(size_t n, int threads, const std::function<size_t(size_t)> &cost,
                             const std::function<void(size_t)> &body) {
  std::vector<std::pair<size_t, size_t>> order(n);  // (cost, index)
  for (size_t i = 0; i < n; ++i) order[i] = {cost(i), i};
  std::sort(order.begin(), order.end(), [](const auto &a, const auto &b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  ParallelForRange(n, threads, 1, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) body(order[k].second);
  });
}

}  // namespace hf
