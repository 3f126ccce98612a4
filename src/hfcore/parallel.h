// Deterministic data parallelism: work is split into fixed index ranges and every index
// writes only its own output, so results do not depend on the thread count.
#ifndef HFCORE_PARALLEL_H_
#define HFCORE_PARALLEL_H_

#include <algorithm>
#include <cstddef>
#include <functional>
#include <iterator>
#include <vector>

namespace hf {

// Number of threads to use when the caller asks for `requested` (<= 0 means all cores).
int ResolveThreadCount(int requested);

// Calls body(begin, end) on disjoint ranges covering [0, n), on up to `threads` threads.
// Ranges are chunks of `grain` indices handed out dynamically; body must only write
// state owned by its indices.
void ParallelForRange(size_t n, int threads, size_t grain,
                      const std::function<void(size_t begin, size_t end)> &body);

// Convenience: body(i) for every i in [0, n), in runs of up to 256 indices (fewer where n
// is small, so that every thread gets some).
void ParallelFor(size_t n, int threads, const std::function<void(size_t i)> &body);

// body(i) for every i in [0, n), one index at a time, handed out by decreasing cost(i) (ties
// by index): for items as uneven as patches, where runs of indices leave the last large ones
// to one thread (dragon's 400 patches were two runs of ParallelFor's 256: half the time on one).
void ParallelForLargestFirst(size_t n, int threads, const std::function<size_t(size_t i)> &cost,
                             const std::function<void(size_t i)> &body);

// first() on a thread of its own while second() runs on this one, where `threads` allows more
// than one (a WebAssembly build without pthreads does not); else first(), then second().
void RunSideBySide(int threads, const std::function<void()> &first,
                   const std::function<void()> &second);

// std::sort(first, last, less) on up to `threads` threads, without a buffer: the range is
// split at a sampled pivot (std::partition), then both sides are sorted side by side. The
// elements `less` holds equivalent must be equal (a total order, or duplicates): then the
// result is std::sort's, the one sorted sequence, on any number of threads.
template <typename It, typename Less>
void ParallelSort(It first, It last, Less less, int threads) {
  const auto n = last - first;
  constexpr std::ptrdiff_t kSerialBelow = std::ptrdiff_t{1} << 16;
  threads = ResolveThreadCount(threads);
  if (threads <= 1 || n < kSerialBelow) {
    std::sort(first, last, less);
    return;
  }
  // The median of 63 evenly spaced elements.
  constexpr int kSamples = 63;
  std::vector<typename std::iterator_traits<It>::value_type> samples;
  samples.reserve(kSamples);
  for (int k = 0; k < kSamples; ++k) samples.push_back(first[n * (2 * k + 1) / (2 * kSamples)]);
  std::nth_element(samples.begin(), samples.begin() + kSamples / 2, samples.end(), less);
  const auto pivot = samples[kSamples / 2];
  const It middle =
      std::partition(first, last, [&](const auto &element) { return less(element, pivot); });
  const int left_threads = threads / 2;
  RunSideBySide(
      threads, [&] { ParallelSort(first, middle, less, left_threads); },
      [&] { ParallelSort(middle, last, less, threads - left_threads); });
}

}  // namespace hf

#endif  // HFCORE_PARALLEL_H_
