// Deterministic data parallelism: work is split into fixed index ranges and every index
// writes only its own output, so results do not depend on the thread count.
#ifndef HFCORE_PARALLEL_H_
#define HFCORE_PARALLEL_H_

#include <algorithm>
#include <cstddef>
#include <functional>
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

// std::sort(v, less) on up to `threads` threads: parts sorted side by side, then merged.
// `less` must be a total order on the values present (no two different elements equivalent),
// so that the result is the one sorted sequence whatever the parts.
template <typename T, typename Less>
void ParallelSort(std::vector<T> *v, int threads, Less less) {
  constexpr size_t kMinPart = size_t{1} << 16;  // below, a thread costs more than it saves
  const size_t n = v->size();
  const size_t parts = std::min<size_t>(static_cast<size_t>(ResolveThreadCount(threads)),
                                        std::max<size_t>(1, n / kMinPart));
  if (parts <= 1) {
    std::sort(v->begin(), v->end(), less);
    return;
  }
  std::vector<size_t> bounds(parts + 1);
  for (size_t p = 0; p <= parts; ++p) bounds[p] = n * p / parts;
  const auto at = [&](size_t part) { return v->begin() + static_cast<std::ptrdiff_t>(bounds[part]); };
  ParallelForRange(parts, threads, 1, [&](size_t begin, size_t end) {
    for (size_t p = begin; p < end; ++p) std::sort(at(p), at(p + 1), less);
  });
  for (size_t width = 1; width < parts; width *= 2) {
    const size_t pairs = (parts + 2 * width - 1) / (2 * width);
    ParallelForRange(pairs, threads, 1, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k) {
        const size_t first = 2 * width * k, middle = std::min(parts, first + width),
                     last = std::min(parts, first + 2 * width);
        if (middle < last) std::inplace_merge(at(first), at(middle), at(last), less);
      }
    });
  }
}

}  // namespace hf

#endif  // HFCORE_PARALLEL_H_
