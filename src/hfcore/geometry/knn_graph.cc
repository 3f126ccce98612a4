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
  graph.points = n;
  graph.per_point = static_cast<uint32_t>(per_point);
  graph.neighbours.assign(n * per_point, 0);
  if (per_point == 0) return graph;
  ParallelForRange(n, threads, 2048, [&](size_t begin, size_t end) {
    std::vector<Neighbour> found;
    for (size_t i = begin; i < end; ++i) {
      // One extra, because the query point is among the results. With duplicate positions the
      // tree may list another copy first, so remove i by index, not by position in the list.
      tree.Knn(points[i], per_point + 1, &found);
      size_t out = graph.begin(i);
      const size_t stop = graph.end(i);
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
  const uint32_t kept = count(0, std::max(0, limit));
  // Point i's first `kept` move to i * kept <= i * per_point: forwards within the array.
  for (size_t i = 0; i < points; ++i)
    for (uint32_t e = 0; e < kept; ++e) neighbours[i * kept + e] = neighbours[begin(i) + e];
  per_point = kept;
  neighbours.resize(points * kept);
  neighbours.shrink_to_fit();
}

}  // namespace hf
