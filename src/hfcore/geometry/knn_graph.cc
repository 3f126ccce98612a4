#include "hfcore/geometry/knn_graph.h"

#include <algorithm>
#include <cmath>

#include "hfcore/parallel.h"

namespace hf {

KnnGraph BuildKnnGraph(const PointList &points, const KdTree3 &tree, int k, int threads) {
  KnnGraph graph;
  graph.k = std::max(0, k);
  const size_t n = points.size();
  const size_t per_point = std::min<size_t>(graph.k, n > 0 ? n - 1 : 0);
  graph.offsets.resize(n + 1);
  for (size_t i = 0; i <= n; ++i) graph.offsets[i] = static_cast<uint32_t>(i * per_point);
  graph.neighbours.assign(n * per_point, 0);
  if (per_point == 0) return graph;
  ParallelForRange(n, threads, 2048, [&](size_t begin, size_t end) {
    std::vector<Neighbour> found;
    for (size_t i = begin; i < end; ++i) {
      // One extra, because the query point is among the results. With duplicate positions the
      // tree may list another copy first, so remove i by index, not by position in the list.
      tree.Knn(points[i], per_point + 1, &found);
      size_t out = graph.offsets[i];
      const size_t stop = graph.offsets[i + 1];
      for (const Neighbour &nb : found) {
        if (nb.index == i || out == stop) continue;
        graph.neighbours[out] = nb.index;
        ++out;
      }
    }
  });
  return graph;
}

void KnnGraph::Truncate(int limit) {
  const size_t n = size();
  uint32_t out = 0;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t first = offsets[i], kept = count(i, std::max(0, limit));
    offsets[i] = out;
    // out <= first: the copy runs forwards within the same array.
    for (uint32_t e = 0; e < kept; ++e) neighbours[out++] = neighbours[first + e];
  }
  if (n > 0) offsets[n] = out;
  neighbours.resize(out);
  neighbours.shrink_to_fit();
}

}  // namespace hf
