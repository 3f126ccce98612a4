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
  // Every point has the same number of neighbours, min(k, n - 1) (or fewer after Truncate):
  // the neighbours of i are neighbours[i * per_point, (i + 1) * per_point), with no offsets
  // array (4 bytes per point: dragon 1.7 MB at the encoder's peak).
  size_t points = 0;
  uint32_t per_point = 0;
  std::vector<uint32_t> neighbours;  // point indices

  size_t size() const { return points; }
  uint32_t begin(size_t i) const { return static_cast<uint32_t>(i * per_point); }
  uint32_t end(size_t i) const { return static_cast<uint32_t>((i + 1) * per_point); }
  // Number of neighbours of i, at most `limit`.
  uint32_t count(size_t /*i*/, int limit) const {
    return limit < 0 || static_cast<uint32_t>(limit) >= per_point ? per_point
                                                                  : static_cast<uint32_t>(limit);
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
