#include "hfcore/mesh_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "hfcore/parallel.h"

namespace hf {
namespace {

constexpr uint32_t kLeafSize = 8;
// Features of a triangle (closest-point regions, and which of them lie on an open border).
constexpr uint8_t kEdgeAB = 1, kEdgeAC = 2, kEdgeBC = 4, kVertexA = 8, kVertexB = 16,
                  kVertexC = 32;
constexpr uint32_t kParallelBuildMin = 1 << 15;  // smaller subtrees are built on one thread
constexpr size_t kGrain = 512;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

bool IsFinite(const Vec3 &p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// x is a float exactly (the range checked first: a cast out of it is undefined).
bool IsFloat(double x) {
  return std::abs(x) <= std::numeric_limits<float>::max() &&
         static_cast<double>(static_cast<float>(x)) == x;
}

}  // namespace

// Ericson, "Real-Time Collision Detection" 5.1.5: find the Voronoi region of p (vertex, edge
// or face) from the signs of dot products, with the b- and c-relative products derived from
// the edge products. In the face region the squared distance is (ap·n)²/|n|², n = ab × ac,
// the most accurate form.
double TriangleMeshDistance::SquaredDistanceToTriangle(const Triangle &t, const Vec3 &p,
                                                       Vec3 *closest, uint8_t *feature) {
  const Vec3 ap = p - t.a;
  const double d1 = t.ab.dot(ap), d2 = t.ac.dot(ap);
  // The closest point q, on the feature `bit` (kEdge* / kVertex*, 0 = the face).
  auto at = [&](const Vec3 &q, uint8_t bit) {
    if (closest) *closest = q;
    if (feature) *feature = bit;
    return (p - q).squaredNorm();
  };
  if (d1 <= 0.0 && d2 <= 0.0) return at(t.a, kVertexA);
  const double ab_ab = t.ab.squaredNorm(), ab_ac = t.ab.dot(t.ac);
  const double d3 = d1 - ab_ab, d4 = d2 - ab_ac;  // ab·(p - b), ac·(p - b)
  if (d3 >= 0.0 && d4 <= d3) return at(Vec3(t.a + t.ab), kVertexB);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return at(Vec3(t.a + v * t.ab), kEdgeAB);
  }
  const double d5 = d1 - ab_ac, d6 = d2 - t.ac.squaredNorm();  // ab·(p - c), ac·(p - c)
  if (d6 >= 0.0 && d5 <= d6) return at(Vec3(t.a + t.ac), kVertexC);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return at(Vec3(t.a + w * t.ac), kEdgeAC);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return at(Vec3(t.a + t.ab + w * (t.ac - t.ab)), kEdgeBC);
  }
  // Face: va, vb, vc > 0 here for a non-degenerate triangle.
  const Vec3 normal = t.ab.cross(t.ac);
  const double along = ap.dot(normal);
  if (closest) {
    const double inv = 1.0 / (va + vb + vc);
    *closest = t.a + (vb * inv) * t.ab + (vc * inv) * t.ac;
  }
  if (feature) *feature = 0;
  return along * along / normal.squaredNorm();
}

StatusOr<TriangleMeshDistance> TriangleMeshDistance::Build(const TriangleMesh &mesh, int threads) {
  return Build(mesh.vertices, mesh.faces, threads);
}

StatusOr<TriangleMeshDistance> TriangleMeshDistance::Build(const PointList &vertices,
                                                           const std::vector<MeshFace> &faces,
                                                           int threads,
                                                           FaceIndices face_indices) {
  for (size_t i = 0; i < vertices.size(); ++i) {
    if (!IsFinite(vertices[i])) {
      return InvalidArgument("mesh vertex " + std::to_string(i) + " has a non-finite coordinate");
    }
  }
  if (faces.size() >= std::numeric_limits<uint32_t>::max()) {
    return InvalidArgument("mesh has too many faces (" + std::to_string(faces.size()) + ")");
  }
  // Which faces are usable, and their centroids (the triangles themselves are made once the
  // hierarchy has fixed their order).
  TriangleMeshDistance mesh;
  std::vector<BuildItem> items;
  items.reserve(faces.size());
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
    const Vec3 &a = vertices[face[0]], &b = vertices[face[1]], &c = vertices[face[2]];
    const Vec3 ab = b - a, ac = c - a;
    const double longest_sq =
        std::max({ab.squaredNorm(), ac.squaredNorm(), (c - b).squaredNorm()});
    if (!(ab.cross(ac).norm() > 1e-14 * longest_sq)) {  // zero area (also coincident vertices)
      ++mesh.faces_skipped_;
      continue;
    }
    items.push_back({Vec3((a + b + c) / 3.0), static_cast<uint32_t>(f)});
  }
  if (items.empty()) return mesh;

  // Open borders: edges of exactly one usable face, and their vertices. The edge keys of all
  // faces sorted, a key that occurs once is a border edge; then each face's edges are looked
  // up among those. Keys alone are sorted (8 bytes per edge; with a face tag beside each it
  // was 16: dragon's 2.6 M edges 42 MB, the peak of reading a mesh's faces for the encoder).
  std::vector<uint8_t> face_border(faces.size(), 0);
  std::vector<uint8_t> vertex_border(vertices.size(), 0);
  {
    auto edge_key = [&](const MeshFace &face, int e) {  // edges ab, ac, bc
      const uint32_t u = face[e == 2 ? 1 : 0], v = face[e == 0 ? 1 : 2];
      return (uint64_t(std::min(u, v)) << 32) | std::max(u, v);
    };
    std::vector<uint64_t> keys;
    keys.reserve(3 * items.size());
    for (const BuildItem &item : items)
      for (int e = 0; e < 3; ++e) keys.push_back(edge_key(faces[item.face], e));
    std::sort(keys.begin(), keys.end());
    std::vector<uint64_t> border;  // ascending
    for (size_t i = 0; i < keys.size();) {
      size_t j = i + 1;
      while (j < keys.size() && keys[j] == keys[i]) ++j;
      if (j == i + 1) border.push_back(keys[i]);
      i = j;
    }
    std::vector<uint64_t>().swap(keys);
    for (const uint64_t key : border) {
      vertex_border[key >> 32] = 1;
      vertex_border[key & 0xffffffffu] = 1;
    }
    if (!border.empty()) {
      for (const BuildItem &item : items)
        for (int e = 0; e < 3; ++e)
          if (std::binary_search(border.begin(), border.end(), edge_key(faces[item.face], e)))
            face_border[item.face] |= static_cast<uint8_t>(kEdgeAB << e);
    }
  }

  // Hierarchy: split at the median centroid along the longest axis of the centroids' box,
  // boxes bottom-up. Deterministic (nth_element on a total order: coordinate, then index).
  const uint32_t n = static_cast<uint32_t>(items.size());
  mesh.nodes_.reserve(2 * (n / kLeafSize + 1));
  int parallel_depth = 0;
  for (int workers = ResolveThreadCount(threads); workers > 1; workers = (workers + 1) / 2) {
    ++parallel_depth;
  }
  BuildNode(mesh.nodes_, items, vertices, faces, 0, n, parallel_depth);
  mesh.nodes_.shrink_to_fit();  // the reserve is a guess, and a node list can grow past it
  bool all_float = true;
  for (size_t i = 0; i < vertices.size() && all_float; ++i)
    for (int k = 0; k < 3; ++k) all_float = all_float && IsFloat(vertices[i][k]);
  if (all_float) {
    mesh.float_vertices_.resize(vertices.size());
    for (size_t i = 0; i < vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) mesh.float_vertices_[i][k] = static_cast<float>(vertices[i][k]);
  } else {
    mesh.vertices_ = vertices;
  }
  mesh.triangles_.resize(n);
  if (face_indices == FaceIndices::kKept) mesh.triangle_face_.resize(n);
  mesh.triangle_border_.resize(n);
  ParallelForRange(n, threads, 4096, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const BuildItem &item = items[i];
      const MeshFace &face = faces[item.face];
      StoredTriangle &t = mesh.triangles_[i];
      for (int c = 0; c < 3; ++c) t.vertex[c] = face[c];
      if (face_indices == FaceIndices::kKept) mesh.triangle_face_[i] = item.face;
      uint8_t border = face_border[item.face];
      if (vertex_border[face[0]]) border |= kVertexA;
      if (vertex_border[face[1]]) border |= kVertexB;
      if (vertex_border[face[2]]) border |= kVertexC;
      mesh.triangle_border_[i] = border;
    }
  });
  return mesh;
}

namespace {

float RoundDown(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
float RoundUp(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

}  // namespace

uint32_t TriangleMeshDistance::BuildNode(std::vector<Node> &nodes, std::vector<BuildItem> &items,
                                         const PointList &vertices,
                                         const std::vector<MeshFace> &faces, uint32_t begin,
                                         uint32_t end, int parallel_depth) {
  const uint32_t index = static_cast<uint32_t>(nodes.size());
  nodes.emplace_back();
  if (end - begin <= kLeafSize) {
    Vec3 lo = vertices[faces[items[begin].face][0]], hi = lo;
    for (uint32_t i = begin; i < end; ++i) {
      for (uint32_t v : faces[items[i].face]) {
        lo = lo.cwiseMin(vertices[v]);
        hi = hi.cwiseMax(vertices[v]);
      }
    }
    Node &node = nodes[index];
    for (int k = 0; k < 3; ++k) {
      node.lo[k] = RoundDown(lo[k]);
      node.hi[k] = RoundUp(hi[k]);
    }
    node.first = begin;
    node.count = end - begin;
    return index;
  }
  Vec3 c_lo = items[begin].centroid, c_hi = c_lo;
  for (uint32_t i = begin + 1; i < end; ++i) {
    c_lo = c_lo.cwiseMin(items[i].centroid);
    c_hi = c_hi.cwiseMax(items[i].centroid);
  }
  int axis = 0;
  const Vec3 extent = c_hi - c_lo;
  if (extent[1] > extent[axis]) axis = 1;
  if (extent[2] > extent[axis]) axis = 2;
  const uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                   [axis](const BuildItem &x, const BuildItem &y) {
                     const double cx = x.centroid[axis], cy = y.centroid[axis];
                     return cx < cy || (cx == cy && x.face < y.face);
                   });
  uint32_t left, right;
  if (parallel_depth > 0 && end - begin >= kParallelBuildMin) {
    // The halves own disjoint item ranges; each is built into a list of its own (indices
    // relative to it), then both are appended with their inner links shifted: the same
    // nodes, in the same order, as the sequential build.
    std::vector<Node> halves[2];
    ParallelForRange(2, 2, 1, [&](size_t h, size_t) {
      BuildNode(halves[h], items, vertices, faces, h == 0 ? begin : mid, h == 0 ? mid : end,
                parallel_depth - 1);
    });
    left = index + 1;
    right = left + static_cast<uint32_t>(halves[0].size());
    for (int h = 0; h < 2; ++h) {
      const uint32_t offset = h == 0 ? left : right;
      for (Node node : halves[h]) {
        if (node.count == 0) node.first += offset;
        nodes.push_back(node);
      }
    }
  } else {
    left = BuildNode(nodes, items, vertices, faces, begin, mid, 0);  // = index + 1
    right = BuildNode(nodes, items, vertices, faces, mid, end, 0);
  }
  Node &node = nodes[index];
  for (int k = 0; k < 3; ++k) {
    node.lo[k] = std::min(nodes[left].lo[k], nodes[right].lo[k]);
    node.hi[k] = std::max(nodes[left].hi[k], nodes[right].hi[k]);
  }
  node.first = right;
  node.count = 0;
  return index;
}

namespace {

// Squared distance from p to a float box (0 inside).
double SquaredDistanceToBox(const Vec3 &p, const float *lo, const float *hi) {
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double below = lo[k] - p[k], above = p[k] - hi[k];
    const double d = below > 0.0 ? below : (above > 0.0 ? above : 0.0);
    sum += d * d;
  }
  return sum;
}

}  // namespace

double TriangleMeshDistance::Search(const Vec3 &q, double sq_bound, uint32_t *triangle) const {
  // Depth-first, nearer child first; a node is skipped when its box is no closer than the best
  // triangle so far. The stack holds (node, squared box distance); its depth is bounded by
  // the tree depth (one entry per level), far below 128 for 2^32 triangles.
  struct Entry {
    uint32_t node;
    double sq_box;
  };
  Entry stack[128];
  int top = 0;
  double best = sq_bound;
  const double root = SquaredDistanceToBox(q, nodes_[0].lo, nodes_[0].hi);
  if (root < best) stack[top++] = {0, root};
  while (top > 0) {
    const Entry entry = stack[--top];
    if (entry.sq_box >= best) continue;
    const Node &node = nodes_[entry.node];
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i) {
        const double d = SquaredDistanceToTriangle(Geometry(triangles_[i]), q, nullptr, nullptr);
        if (d < best) {
          best = d;
          *triangle = i;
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
  return best;
}

MeshClosestPoint TriangleMeshDistance::ClosestPoint(const Vec3 &q) const {
  uint32_t hint = kNoHint;
  return ClosestPointNear(q, &hint);
}

MeshClosestPoint TriangleMeshDistance::ClosestPointNear(const Vec3 &q, uint32_t *hint) const {
  MeshClosestPoint result;
  if (!IsFinite(q)) {
    result.sq_distance = std::numeric_limits<double>::quiet_NaN();
    return result;
  }
  result.sq_distance = kInfinity;
  if (triangles_.empty()) return result;
  uint32_t best = *hint < triangles_.size() ? *hint : kNoHint;
  const double bound =
      best == kNoHint ? kInfinity
                      : SquaredDistanceToTriangle(Geometry(triangles_[best]), q, nullptr,
                                                  nullptr);
  Search(q, bound, &best);
  *hint = best;
  const StoredTriangle &stored = triangles_[best];
  const Triangle t = Geometry(stored);
  uint8_t feature = 0;
  result.sq_distance = SquaredDistanceToTriangle(t, q, &result.point, &feature);
  result.face = triangle_face_.empty() ? kNoFace : triangle_face_[best];
  if ((feature & triangle_border_[best]) != 0) {
    const Vec3 offset = q - result.point;
    const Vec3 normal = t.ab.cross(t.ac);
    const double along = offset.dot(normal);
    const double lateral_sq = offset.squaredNorm() - along * along / normal.squaredNorm();
    result.beyond_border = lateral_sq > 1e-12 * offset.squaredNorm();  // above rounding noise
  }
  return result;
}

namespace {

// Whether the segment origin + t * direction, t in [t_min, t_max], meets the box (slab test;
// the float box is already rounded outwards). `inverse`: 1 / direction, per axis (made once
// per line: three divisions per node were a third of the resampling's crossings).
bool SegmentMeetsBox(const Vec3 &origin, const Vec3 &direction, const Vec3 &inverse,
                     double t_min, double t_max, const float *lo, const float *hi) {
  for (int k = 0; k < 3; ++k) {
    if (direction[k] == 0.0) {
      if (origin[k] < lo[k] || origin[k] > hi[k]) return false;
      continue;
    }
    const double inv = inverse[k];
    double t0 = (lo[k] - origin[k]) * inv, t1 = (hi[k] - origin[k]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    t_min = std::max(t_min, t0);
    t_max = std::min(t_max, t1);
    if (t_min > t_max) return false;
  }
  return true;
}

}  // namespace

void TriangleMeshDistance::LineHits(const Vec3 &origin, const Vec3 &direction, double t_min,
                                    double t_max, std::vector<LineHit> *hits) const {
  if (triangles_.empty() || !IsFinite(origin) || !IsFinite(direction) || !std::isfinite(t_min) ||
      !std::isfinite(t_max) || !(t_min <= t_max)) {
    return;
  }
  // Möller–Trumbore with a relative tolerance on the barycentric bounds, so that a line
  // through a shared edge is not lost between its two faces by rounding.
  constexpr double kEdgeSlack = 1e-12;
  const Vec3 inverse(1.0 / direction[0], 1.0 / direction[1], 1.0 / direction[2]);
  const double direction_norm = direction.norm();
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node &node = nodes_[stack[--top]];
    if (!SegmentMeetsBox(origin, direction, inverse, t_min, t_max, node.lo, node.hi)) continue;
    if (node.count == 0) {
      stack[top++] = node.first;
      stack[top++] = static_cast<uint32_t>(&node - nodes_.data()) + 1;
      continue;
    }
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      const Triangle tri = Geometry(triangles_[i]);
      const Vec3 p = direction.cross(tri.ac);
      const double det = tri.ab.dot(p);
      const Vec3 normal = tri.ab.cross(tri.ac);
      // Parallel to the plane (within rounding): the line grazes or misses the face.
      if (!(std::abs(det) > 1e-12 * normal.norm() * direction_norm)) continue;
      const double inv = 1.0 / det;
      const Vec3 s = origin - tri.a;
      const double u = s.dot(p) * inv;
      if (u < -kEdgeSlack || u > 1.0 + kEdgeSlack) continue;
      const Vec3 q = s.cross(tri.ab);
      const double v = direction.dot(q) * inv;
      if (v < -kEdgeSlack || u + v > 1.0 + kEdgeSlack) continue;
      const double t = tri.ac.dot(q) * inv;
      if (t < t_min || t > t_max) continue;
      hits->push_back({t, normal.normalized(), triangle_face_.empty() ? kNoFace : triangle_face_[i]});
    }
  }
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
  std::vector<uint8_t> beyond(samples);
  ParallelForRange(samples, threads, kGrain, [&](size_t begin, size_t end) {
    // Neighbouring points are usually near each other: each query seeds the next.
    uint32_t hint = TriangleMeshDistance::kNoHint;
    for (size_t s = begin; s < end; ++s) {
      const MeshClosestPoint closest = mesh.ClosestPointNear(points[s * stride], &hint);
      sq[s] = closest.sq_distance;
      beyond[s] = closest.beyond_border;
    }
  });
  // Summed in index order: the result does not depend on the thread count.
  double sum = 0.0, border_sum = 0.0, max_sq = 0.0;
  for (size_t s = 0; s < samples; ++s) {
    sum += sq[s];
    if (beyond[s]) {
      border_sum += sq[s];
      ++result.border_points;
    }
    if (sq[s] > max_sq || std::isnan(sq[s])) max_sq = sq[s];  // NaN, once seen, stays
  }
  result.samples = samples;
  result.rms = std::sqrt(sum / static_cast<double>(samples));
  result.max = std::sqrt(max_sq);
  result.border_fraction = sum > 0.0 ? border_sum / sum : 0.0;
  if (distances) {
    distances->resize(samples);
    for (size_t s = 0; s < samples; ++s) (*distances)[s] = std::sqrt(sq[s]);
  }
  return result;
}

}  // namespace hf
