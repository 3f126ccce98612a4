// The k-nearest-neighbour graph of a point set, computed once and shared by the geometry stages
// (normal estimation, orientation, partition boundaries) so that the k-d tree is queried once.
#ifndef HFCORE_GEOMETRY_KNN_GRAPH_H_
#define HFCORE_GEOMETRY_KNN_GRAPH_H_

#include <cmath>
#include <cstdint>
#include <vector>

#include "hfcore/geometry/neighbours.h"
#include "hfcore/types.h"

namespace hf {

// For every point, its k nearest OTHER points (the point itself excluded, duplicates of its
// position included), nearest first. Points with fewer than k others have fewer neighbours.
struct KnnGraph {
  int k = 0;
  std::vector<uint32_t> offsets;     // size n + 1: neighbours of i are [offsets[i], offsets[i+1])
  std::vector<uint32_t> neighbours;  // point indices

  size_t size() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  uint32_t begin(size_t i) const { return offsets[i]; }
  uint32_t end(size_t i) const { return offsets[i + 1]; }
  // Number of neighbours of i, at most `limit`.
  uint32_t count(size_t i, int limit) const {
    const uint32_t n = offsets[i + 1] - offsets[i];
    return limit < 0 || static_cast<uint32_t>(limit) >= n ? n : static_cast<uint32_t>(limit);
  }
  // Distance from point i to point `neighbour` (one of its neighbours), as a float. Recomputed
  // from the graph's points rather than stored (dragon: 19 MB less; only mean spacings need
  // it): the squares are summed in the order of the k-d tree's metric, so it is the value the
  // search found.
  static float Distance(const PointList &points, size_t i, uint32_t neighbour) {
    double sq = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double d = points[i][a] - points[neighbour][a];
      sq += d * d;
    }
    return static_cast<float>(std::sqrt(sq));
  }
  // Mean Distance from point i to its first `limit` neighbours (all if < 0); 0 without any.
  double MeanDistance(const PointList &points, size_t i, int limit) const {
    const uint32_t n = count(i, limit);
    double sum = 0.0;
    for (uint32_t e = 0; e < n; ++e) sum += Distance(points, i, neighbours[begin(i) + e]);
    return n > 0 ? sum / n : 0.0;
  }
  // Keeps the first `limit` (>= 0) neighbours of every point, nearest first as before, and
  // frees the rest; k stays what the graph was built for.
  void Truncate(int limit);
};

// Deterministic for any thread count.
KnnGraph BuildKnnGraph(const PointList &points, const KdTree3 &tree, int k, int threads);

}  // namespace hf

#endif  // HFCORE_GEOMETRY_KNN_GRAPH_H_
