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

  // Candidate edges from every point to its k nearest neighbours, weighted in parallel.
  std::vector<WeightedEdge> edges(static_cast<size_t>(graph.offsets[n]));
  std::vector<uint8_t> used(edges.size(), 0);
  ParallelForRange(n, options.threads, 4096, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const uint32_t count = graph.count(i, k);
      for (uint32_t e = 0; e < count; ++e) {
        const size_t slot = graph.begin(i) + e;
        const uint32_t j = graph.neighbours[slot];
        double w = 1.0 - std::abs(nrm[i].dot(nrm[j]));
        const Vec3 d = points[j] - points[i];
        const double len = d.norm();
        if (options.across_sheet_weight > 0.0 && len > 0.0) {
          w += options.across_sheet_weight * 0.5 *
               (std::abs(d.dot(nrm[i])) + std::abs(d.dot(nrm[j]))) / len;
        }
        edges[slot] = WeightedEdge{static_cast<float>(std::max(0.0, w)),
                                   static_cast<uint32_t>(std::min<size_t>(i, j)),
                                   static_cast<uint32_t>(std::max<size_t>(i, j))};
        used[slot] = 1;
      }
    }
  });
  size_t kept = 0;
  for (size_t s = 0; s < edges.size(); ++s)
    if (used[s]) edges[kept++] = edges[s];
  edges.resize(kept);
  std::sort(edges.begin(), edges.end(), [](const WeightedEdge &x, const WeightedEdge &y) {
    if (x.weight != y.weight) return x.weight < y.weight;
    if (x.a != y.a) return x.a < y.a;
    return x.b < y.b;
  });

  // Kruskal: minimum spanning forest (duplicate edges are rejected as closing a cycle).
  UnionFind forest(n);
  std::vector<uint32_t> degree(n + 1, 0);
  std::vector<std::pair<uint32_t, uint32_t>> tree_edges;
  tree_edges.reserve(n);
  for (const WeightedEdge &e : edges) {
    if (!forest.Union(e.a, e.b)) continue;
    tree_edges.emplace_back(e.a, e.b);
    ++degree[e.a];
    ++degree[e.b];
  }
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
