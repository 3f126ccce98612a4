#include "hfcore/geometry/orientation.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "hfcore/parallel.h"

namespace hf {
namespace {

struct WeightedEdge {
  float weight;
  uint32_t a, b;  // a < b
};

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  uint32_t Find(uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  bool Union(uint32_t a, uint32_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return false;
    // Smaller root wins: deterministic.
    if (a < b)
      parent_[b] = a;
    else
      parent_[a] = b;
    return true;
  }

 private:
  std::vector<uint32_t> parent_;
};

}  // namespace

Status OrientNormals(const PointList &points, const KnnGraph &graph,
                     const OrientationOptions &options, PointList *normals,
                     OrientationStats *stats) {
  const size_t n = points.size();
  if (normals == nullptr || normals->size() != n) {
    return InvalidArgument("OrientNormals: need one normal per point");
  }
  if (graph.size() != n) return InvalidArgument("OrientNormals: neighbour graph size mismatch");
  OrientationStats local;
  if (n == 0) {
    if (stats) *stats = local;
    return Status::Ok();
  }
  PointList &nrm = *normals;
  const int k = std::max(1, std::min(options.neighbours, graph.k));

  // Candidate edges from every point to its k nearest neighbours, weighted in parallel. Each
  // undirected edge is taken once: where its smaller end lists it, else where its larger end
  // does. Weights are symmetric, so this is the list of every slot without the duplicates
  // that Kruskal rejects anyway (the same forest): 5.7 of 10 slots on a sampled surface. It
  // was the encoder's peak when reading an 8 M-point PLY file (1.44 GiB of 2.62).
  auto lists = [&](uint32_t i, uint32_t j) {
    const uint32_t first = graph.begin(i), count = graph.count(i, k);
    for (uint32_t e = 0; e < count; ++e) {
      if (graph.neighbours[first + e] == j) return true;
    }
    return false;
  };
  auto taken_by = [&](uint32_t i, uint32_t j) { return i < j || !lists(j, i); };
  constexpr size_t kBlock = 4096;
  const size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<size_t> block_start(blocks + 1, 0);
  ParallelFor(blocks, options.threads, [&](size_t b) {
    size_t taken = 0;
    for (size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      const uint32_t count = graph.count(i, k);
      for (uint32_t e = 0; e < count; ++e)
        taken += taken_by(uint32_t(i), graph.neighbours[graph.begin(i) + e]);
    }
    block_start[b + 1] = taken;
  });
  std::partial_sum(block_start.begin(), block_start.end(), block_start.begin());
  std::vector<WeightedEdge> edges(block_start[blocks]);
  ParallelFor(blocks, options.threads, [&](size_t b) {
    size_t slot = block_start[b];
    for (size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      const uint32_t count = graph.count(i, k);
      for (uint32_t e = 0; e < count; ++e) {
        const uint32_t j = graph.neighbours[graph.begin(i) + e];
        if (!taken_by(uint32_t(i), j)) continue;
        double w = 1.0 - std::abs(nrm[i].dot(nrm[j]));
        const Vec3 d = points[j] - points[i];
        const double len = d.norm();
        if (options.across_sheet_weight > 0.0 && len > 0.0) {
          w += options.across_sheet_weight * 0.5 *
               (std::abs(d.dot(nrm[i])) + std::abs(d.dot(nrm[j]))) / len;
        }
        edges[slot++] = WeightedEdge{static_cast<float>(std::max(0.0, w)),
                                     static_cast<uint32_t>(std::min<size_t>(i, j)),
                                     static_cast<uint32_t>(std::max<size_t>(i, j))};
      }
    }
  });
  // A total order (an edge is listed once), so the same sequence on any number of threads.
  ParallelSort(
      edges.begin(), edges.end(),
      [](const WeightedEdge &x, const WeightedEdge &y) {
        if (x.weight != y.weight) return x.weight < y.weight;
        if (x.a != y.a) return x.a < y.a;
        return x.b < y.b;
      },
      options.threads);

  // Kruskal: minimum spanning forest.
  std::vector<uint32_t> degree(n + 1, 0);
  std::vector<std::pair<uint32_t, uint32_t>> tree_edges;
  tree_edges.reserve(n);
  {
    UnionFind forest(n);
    for (const WeightedEdge &e : edges) {
      if (!forest.Union(e.a, e.b)) continue;
      tree_edges.emplace_back(e.a, e.b);
      ++degree[e.a];
      ++degree[e.b];
    }
  }
  std::vector<WeightedEdge>().swap(edges);
  // Adjacency of the forest (CSR).
  std::vector<uint32_t> start(n + 1, 0);
  for (size_t i = 0; i < n; ++i) start[i + 1] = start[i] + degree[i];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  std::vector<uint32_t> adjacent(start[n]);
  for (const auto &[a, b] : tree_edges) {
    adjacent[fill[a]++] = b;
    adjacent[fill[b]++] = a;
  }

  // Propagate signs by breadth-first search from the smallest index of each component.
  std::vector<uint8_t> visited(n, 0);
  std::vector<uint32_t> queue;
  queue.reserve(n);
  std::vector<uint32_t> component_members;
  for (uint32_t root = 0; root < n; ++root) {
    if (visited[root]) continue;
    ++local.components;
    queue.clear();
    queue.push_back(root);
    visited[root] = 1;
    for (size_t head = 0; head < queue.size(); ++head) {
      const uint32_t i = queue[head];
      for (uint32_t s = start[i]; s < start[i + 1]; ++s) {
        const uint32_t j = adjacent[s];
        if (visited[j]) continue;
        visited[j] = 1;
        if (nrm[i].dot(nrm[j]) < 0.0) {
          nrm[j] = -nrm[j];
          ++local.flipped;
        }
        queue.push_back(j);
      }
    }
    if (!options.outward || queue.size() < 4) continue;
    // Outward: sign of sum (p - c).n * area, area ~ squared mean neighbour distance (so that
    // unevenly sampled parts count by their surface area, not their point count).
    Vec3 centroid = Vec3::Zero();
    for (uint32_t i : queue) centroid += points[i];
    centroid /= static_cast<double>(queue.size());
    double volume = 0.0;
    for (uint32_t i : queue) {
      const double spacing = graph.MeanDistance(points, i, k);
      volume += (points[i] - centroid).dot(nrm[i]) * spacing * spacing;
    }
    if (volume < 0.0) {
      for (uint32_t i : queue) nrm[i] = -nrm[i];
      ++local.components_flipped;
    }
  }
  if (stats) *stats = local;
  return Status::Ok();
}

}  // namespace hf
