#include "hfcore/mesh_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "hfcore/parallel.h"

namespace hf {
namespace {

constexpr uint32_t kLeafSize = 4;
constexpr size_t kGrain = 512;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

bool IsFinite(const Vec3 &p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// Squared distance from p to the box [lo, hi] (0 inside).
double SquaredDistanceToBox(const Vec3 &p, const Vec3 &lo, const Vec3 &hi) {
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double below = lo[k] - p[k], above = p[k] - hi[k];
    const double d = below > 0.0 ? below : (above > 0.0 ? above : 0.0);
    sum += d * d;
  }
  return sum;
}

}  // namespace

// Ericson, "Real-Time Collision Detection" 5.1.5: find the Voronoi region of p (vertex, edge
// or face) from the signs of dot products, with the b- and c-relative products derived from
// the precomputed edge products. In the face region the distance is taken along the unit
// normal, which is the most accurate form.
double TriangleMeshDistance::SquaredDistanceToTriangle(const Triangle &t, const Vec3 &p,
                                                       Vec3 *closest) {
  const Vec3 ap = p - t.a;
  const double d1 = t.ab.dot(ap), d2 = t.ac.dot(ap);
  auto at = [&](const Vec3 &q) {
    if (closest) *closest = q;
    return (p - q).squaredNorm();
  };
  if (d1 <= 0.0 && d2 <= 0.0) return at(t.a);  // vertex a
  const double d3 = d1 - t.ab_ab, d4 = d2 - t.ab_ac;  // ab·(p - b), ac·(p - b)
  if (d3 >= 0.0 && d4 <= d3) return at(Vec3(t.a + t.ab));  // vertex b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {  // edge ab
    const double v = d1 / (d1 - d3);
    return at(Vec3(t.a + v * t.ab));
  }
  const double d5 = d1 - t.ab_ac, d6 = d2 - t.ac_ac;  // ab·(p - c), ac·(p - c)
  if (d6 >= 0.0 && d5 <= d6) return at(Vec3(t.a + t.ac));  // vertex c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {  // edge ac
    const double w = d2 / (d2 - d6);
    return at(Vec3(t.a + w * t.ac));
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {  // edge bc
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return at(Vec3(t.a + t.ab + w * (t.ac - t.ab)));
  }
  // Face: va, vb, vc > 0 here for a non-degenerate triangle.
  const double height = ap.dot(t.unit_normal);
  if (closest) {
    const double inv = 1.0 / (va + vb + vc);
    *closest = t.a + (vb * inv) * t.ab + (vc * inv) * t.ac;
  }
  return height * height;
}

StatusOr<TriangleMeshDistance> TriangleMeshDistance::Build(const TriangleMesh &mesh) {
  return Build(mesh.vertices, mesh.faces);
}

StatusOr<TriangleMeshDistance> TriangleMeshDistance::Build(const PointList &vertices,
                                                           const std::vector<MeshFace> &faces) {
  for (size_t i = 0; i < vertices.size(); ++i) {
    if (!IsFinite(vertices[i])) {
      return InvalidArgument("mesh vertex " + std::to_string(i) + " has a non-finite coordinate");
    }
  }
  if (faces.size() >= std::numeric_limits<uint32_t>::max()) {
    return InvalidArgument("mesh has too many faces (" + std::to_string(faces.size()) + ")");
  }
  TriangleMeshDistance mesh;
  std::vector<Triangle> triangles;
  triangles.reserve(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    const MeshFace &face = faces[f];
    for (int c = 0; c < 3; ++c) {
      if (face[c] >= vertices.size()) {
        return InvalidArgument("mesh face " + std::to_string(f) + " has vertex index " +
                               std::to_string(face[c]) + " out of range (" +
                               std::to_string(vertices.size()) + " vertices)");
      }
    }
    if (face[0] == face[1] || face[1] == face[2] || face[0] == face[2]) {
      ++mesh.faces_skipped_;
      continue;
    }
    Triangle t;
    t.a = vertices[face[0]];
    t.ab = vertices[face[1]] - t.a;
    t.ac = vertices[face[2]] - t.a;
    const Vec3 normal = t.ab.cross(t.ac);
    const double longest_sq =
        std::max({t.ab.squaredNorm(), t.ac.squaredNorm(), (t.ac - t.ab).squaredNorm()});
    const double area2 = normal.norm();
    if (!(area2 > 1e-14 * longest_sq)) {  // zero area (also coincident vertices)
      ++mesh.faces_skipped_;
      continue;
    }
    t.unit_normal = normal / area2;
    t.ab_ab = t.ab.squaredNorm();
    t.ab_ac = t.ab.dot(t.ac);
    t.ac_ac = t.ac.squaredNorm();
    t.face = static_cast<uint32_t>(f);
    triangles.push_back(t);
  }
  if (triangles.empty()) return mesh;

  // Hierarchy: boxes of the triangles, split at the median centroid along the longest axis of
  // the centroids' box. Deterministic (nth_element on a total order: coordinate, then index).
  const uint32_t n = static_cast<uint32_t>(triangles.size());
  std::vector<Vec3> centroids(n), lo(n), hi(n);
  for (uint32_t i = 0; i < n; ++i) {
    const Triangle &t = triangles[i];
    const Vec3 b = t.a + t.ab, c = t.a + t.ac;
    lo[i] = t.a.cwiseMin(b).cwiseMin(c);
    hi[i] = t.a.cwiseMax(b).cwiseMax(c);
    centroids[i] = (t.a + b + c) / 3.0;
  }
  std::vector<uint32_t> order(n);
  for (uint32_t i = 0; i < n; ++i) order[i] = i;
  mesh.nodes_.reserve(2 * (n / kLeafSize + 1));
  mesh.BuildNode(order, centroids, lo, hi, 0, n);
  mesh.triangles_.resize(n);
  for (uint32_t i = 0; i < n; ++i) mesh.triangles_[i] = triangles[order[i]];
  return mesh;
}

uint32_t TriangleMeshDistance::BuildNode(std::vector<uint32_t> &order,
                                         const std::vector<Vec3> &centroids,
                                         const std::vector<Vec3> &lo, const std::vector<Vec3> &hi,
                                         uint32_t begin, uint32_t end) {
  const uint32_t index = static_cast<uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Vec3 box_lo = lo[order[begin]], box_hi = hi[order[begin]];
  Vec3 c_lo = centroids[order[begin]], c_hi = c_lo;
  for (uint32_t i = begin + 1; i < end; ++i) {
    box_lo = box_lo.cwiseMin(lo[order[i]]);
    box_hi = box_hi.cwiseMax(hi[order[i]]);
    c_lo = c_lo.cwiseMin(centroids[order[i]]);
    c_hi = c_hi.cwiseMax(centroids[order[i]]);
  }
  nodes_[index].lo = box_lo;
  nodes_[index].hi = box_hi;
  if (end - begin <= kLeafSize) {
    nodes_[index].first = begin;
    nodes_[index].count = end - begin;
    return index;
  }
  int axis = 0;
  const Vec3 extent = c_hi - c_lo;
  if (extent[1] > extent[axis]) axis = 1;
  if (extent[2] > extent[axis]) axis = 2;
  const uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                   [&](uint32_t x, uint32_t y) {
                     const double cx = centroids[x][axis], cy = centroids[y][axis];
                     return cx < cy || (cx == cy && x < y);
                   });
  BuildNode(order, centroids, lo, hi, begin, mid);  // left child = index + 1
  const uint32_t right = BuildNode(order, centroids, lo, hi, mid, end);
  nodes_[index].first = right;
  nodes_[index].count = 0;
  return index;
}

MeshClosestPoint TriangleMeshDistance::ClosestPoint(const Vec3 &q) const {
  MeshClosestPoint result;
  if (!IsFinite(q)) {
    result.sq_distance = std::numeric_limits<double>::quiet_NaN();
    return result;
  }
  result.sq_distance = kInfinity;
  if (nodes_.empty()) return result;
  // Depth-first, nearer child first; a node is skipped when its box is no closer than the best
  // triangle so far. The stack holds (node, squared box distance); its depth is bounded by
  // the tree depth (one entry per level), far below 128 for 2^32 triangles.
  struct Entry {
    uint32_t node;
    double sq_box;
  };
  Entry stack[128];
  int top = 0;
  stack[top++] = {0, SquaredDistanceToBox(q, nodes_[0].lo, nodes_[0].hi)};
  double best = kInfinity;
  uint32_t best_triangle = 0;
  while (top > 0) {
    const Entry entry = stack[--top];
    if (entry.sq_box >= best) continue;
    const Node &node = nodes_[entry.node];
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i) {
        const double d = SquaredDistanceToTriangle(triangles_[i], q, nullptr);
        if (d < best) {
          best = d;
          best_triangle = i;
        }
      }
      continue;
    }
    const uint32_t left = entry.node + 1, right = node.first;
    const double d_left = SquaredDistanceToBox(q, nodes_[left].lo, nodes_[left].hi);
    const double d_right = SquaredDistanceToBox(q, nodes_[right].lo, nodes_[right].hi);
    // Push the farther child first so that the nearer one is visited next.
    if (d_left <= d_right) {
      if (d_right < best) stack[top++] = {right, d_right};
      if (d_left < best) stack[top++] = {left, d_left};
    } else {
      if (d_left < best) stack[top++] = {left, d_left};
      if (d_right < best) stack[top++] = {right, d_right};
    }
  }
  const Triangle &t = triangles_[best_triangle];
  result.sq_distance = SquaredDistanceToTriangle(t, q, &result.point);
  result.face = t.face;
  return result;
}

double TriangleMeshDistance::Distance(const Vec3 &q) const {
  return std::sqrt(SquaredDistance(q));
}

PointsToMeshDistance MeasurePointsToMesh(const TriangleMeshDistance &mesh, const PointList &points,
                                         int threads, std::vector<double> *distances,
                                         size_t max_samples) {
  PointsToMeshDistance result;
  if (distances) distances->clear();
  if (points.empty()) return result;
  const size_t stride =
      max_samples == 0 ? 1 : std::max<size_t>(1, (points.size() + max_samples - 1) / max_samples);
  const size_t samples = (points.size() + stride - 1) / stride;
  std::vector<double> sq(samples);
  ParallelForRange(samples, threads, kGrain, [&](size_t begin, size_t end) {
    for (size_t s = begin; s < end; ++s) sq[s] = mesh.SquaredDistance(points[s * stride]);
  });
  // Summed in index order: the result does not depend on the thread count.
  double sum = 0.0, max_sq = 0.0;
  for (size_t s = 0; s < samples; ++s) {
    sum += sq[s];
    max_sq = std::max(max_sq, sq[s]);
  }
  result.samples = samples;
  result.rms = std::sqrt(sum / static_cast<double>(samples));
  result.max = std::sqrt(max_sq);
  if (distances) {
    distances->resize(samples);
    for (size_t s = 0; s < samples; ++s) (*distances)[s] = std::sqrt(sq[s]);
  }
  return result;
}

}  // namespace hf
