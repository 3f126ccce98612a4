// Deterministic data parallelism: work is split into fixed index ranges and every index
// writes only its own output, so results do not depend on the thread count.
#ifndef HFCORE_PARALLEL_H_
#define HFCORE_PARALLEL_H_

#include <cstddef>
#include <functional>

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

}  // namespace hf

#endif  // HFCORE_PARALLEL_H_
