// Exact distance from points to a triangle mesh: a bounding-volume hierarchy over the
// triangles and Ericson's region-based closest point on a triangle ("Real-Time Collision
// Detection", 5.1.5), all in double precision. Used by the metrics (e_mesh, docs/metrics.md)
// and available to the encoder.
#ifndef HFCORE_MESH_DISTANCE_H_
#define HFCORE_MESH_DISTANCE_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

using MeshFace = std::array<uint32_t, 3>;  // vertex indices of one triangle

// A triangle mesh: vertex positions and triangles as index triples into them.
struct TriangleMesh {
  PointList vertices;
  std::vector<MeshFace> faces;
};

// The closest point of a mesh to a query.
struct MeshClosestPoint {
  double sq_distance = 0;  // squared distance; +infinity for a mesh without faces
  Vec3 point = Vec3::Zero();
  uint32_t face = 0;  // index into the faces given to Build (kNoFace if it kept none)
  // The query lies beyond an open border of the mesh (past a hole or a scan border): its
  // closest point is on an edge of only one usable face, or on a vertex of such an edge, and
  // the offset to it is not along the normal of the closest face (more than 1e-6 of it lies in
  // the face's plane; a query straight above or below a border edge is not beyond it).
  bool beyond_border = false;
};

// Static, self-contained (copies what it needs: the input may be freed) and immutable after
// Build; queries are const and thread-safe.
class TriangleMeshDistance {
 public:
  // Errors (InvalidArgument): a non-finite vertex coordinate, or a face with a vertex index
  // >= vertices.size() (the message names the first one). Degenerate faces — a repeated
  // index, or zero area (collinear vertices, |cross| <= 1e-14 * longest edge²) — are legal
  // and skipped: they add no surface that their edges' other faces do not already have.
  // A mesh without (usable) faces builds; every distance to it is +infinity (empty() is true).
  // Up to `threads` threads (<= 0: all cores) build the hierarchy; it is the same for any count.
  // FaceIndices::kDropped keeps no input face index per triangle (4 bytes each: dragon's
  // 871 k faces 3.5 MB at the encoder's peak): results then name none (kNoFace).
  enum class FaceIndices { kKept, kDropped };
  static constexpr uint32_t kNoFace = 0xffffffffu;
  static StatusOr<TriangleMeshDistance> Build(const PointList &vertices,
                                              const std::vector<MeshFace> &faces, int threads = 0,
                                              FaceIndices face_indices = FaceIndices::kKept);
  static StatusOr<TriangleMeshDistance> Build(const TriangleMesh &mesh, int threads = 0);

  TriangleMeshDistance() = default;

  bool empty() const { return triangles_.empty(); }
  size_t faces_used() const { return triangles_.size(); }
  size_t faces_skipped() const { return faces_skipped_; }  // degenerate faces

  // The closest point on the mesh to q: exact up to rounding (~1e-16 relative). Ties go to
  // one of the closest faces, always the same one. A non-finite q gives sq_distance NaN.
  MeshClosestPoint ClosestPoint(const Vec3 &q) const;
  double SquaredDistance(const Vec3 &q) const { return ClosestPoint(q).sq_distance; }
  double Distance(const Vec3 &q) const;

  // As ClosestPoint, faster for a run of queries near each other: *hint is an opaque value,
  // kNoHint for the first query, then whatever the previous call left there (the triangle it
  // found, which seeds the search bound). The distance does not depend on the hint; among
  // equidistant faces the one reported may.
  static constexpr uint32_t kNoHint = 0xffffffffu;
  MeshClosestPoint ClosestPointNear(const Vec3 &q, uint32_t *hint) const;

  // Where the line origin + t * direction crosses the mesh for t in [t_min, t_max]: appends
  // one LineHit per crossed triangle (a crossing through a shared edge may appear once per
  // face), in no particular order. Triangles the line runs within (parallel, in their plane)
  // give no hit. A non-finite argument gives none.
  struct LineHit {
    double t;
    Vec3 normal;  // unit normal of the crossed face, by its winding (b - a) x (c - a)
    uint32_t face;  // kNoFace if Build kept none
  };
  void LineHits(const Vec3 &origin, const Vec3 &direction, double t_min, double t_max,
                std::vector<LineHit> *hits) const;

 private:
  // One usable triangle as stored: its vertices by index into the vertex copy (12 bytes
  // instead of the 80 of its coordinates and edges: dragon's 871 k faces took 70 MB, a fifth of
  // the encoder's peak), in leaf order. Its input face and border bits, which only a result
  // reads, lie apart (triangle_face_, triangle_border_): the searches stream 12 bytes per
  // triangle, not 20.
  struct StoredTriangle {
    uint32_t vertex[3];
  };
  // Its geometry, made where a query needs it: vertex a and the edges b - a, c - a (the
  // rest is recomputed), the same doubles for every query.
  struct Triangle {
    Vec3 a, ab, ac;
  };
  Triangle Geometry(const StoredTriangle &t) const {
    const Vec3 a = Vertex(t.vertex[0]);
    return {a, Vertex(t.vertex[1]) - a, Vertex(t.vertex[2]) - a};
  }
  Vec3 Vertex(uint32_t i) const {
    if (float_vertices_.empty()) return vertices_[i];
    const std::array<float, 3> &v = float_vertices_[i];
    return Vec3(v[0], v[1], v[2]);
  }
  // Boxes in float, rounded outwards: half the memory traffic, and still a lower bound.
  struct Node {
    float lo[3], hi[3];  // bounding box of the node's triangles
    uint32_t first;      // leaf: first triangle; inner: index of the right child (left = this + 1)
    uint32_t count;      // leaf: number of triangles; inner: 0
  };
  struct BuildItem {
    Vec3 centroid;
    uint32_t face;
  };

  // `closest` and `feature` (the edge or vertex bit of the closest point, 0 inside the face)
  // are optional outputs.
  static double SquaredDistanceToTriangle(const Triangle &t, const Vec3 &p, Vec3 *closest,
                                          uint8_t *feature);
  // Appends the subtree of items [begin, end) to `nodes` depth first; returns its root index.
  // Below `parallel_depth` levels the two halves are built concurrently and spliced.
  static uint32_t BuildNode(std::vector<Node> &nodes, std::vector<BuildItem> &items,
                            const PointList &vertices, const std::vector<MeshFace> &faces,
                            uint32_t begin, uint32_t end, int parallel_depth);
  // Closest triangle (index into triangles_) within sq_bound (exclusive), or none: returns
  // sq_bound and leaves *triangle unchanged.
  double Search(const Vec3 &q, double sq_bound, uint32_t *triangle) const;

  // A copy of the input's vertices: in float where every coordinate is one exactly (as a
  // Draco mesh's are; dragon: 5 MB less at the encoder's peak), else in double.
  std::vector<std::array<float, 3>> float_vertices_;
  PointList vertices_;
  std::vector<StoredTriangle> triangles_;  // in leaf order
  std::vector<uint32_t> triangle_face_;     // index into the input faces, per triangle, or empty
  // Which edges / vertices lie on an open border (kEdge* | kVertex* bits), per triangle.
  std::vector<uint8_t> triangle_border_;
  std::vector<Node> nodes_;                // depth first; nodes_[0] is the root
  size_t faces_skipped_ = 0;
};

// Distance of a point set to a mesh: root of the mean of squared distances, and the maximum.
struct PointsToMeshDistance {
  size_t samples = 0;  // points measured
  double rms = 0;
  double max = 0;
  // Points beyond an open border (MeshClosestPoint::beyond_border): past where the surface
  // ends. border_fraction = their share of the sum of squared distances (0 if that sum is 0).
  size_t border_points = 0;
  double border_fraction = 0;
};

// Measures every point (or, with max_samples > 0, every k-th, k the smallest stride leaving at
// most max_samples: an estimate for searches over many candidates) on up to `threads` threads
// (<= 0: all cores). Squared distances are summed in index order, so the result is the same
// for any thread count. `distances` (optional) receives the distance of every measured point,
// in order. An empty point set gives zeros; an empty mesh gives +infinity; a non-finite point
// makes rms and max NaN.
PointsToMeshDistance MeasurePointsToMesh(const TriangleMeshDistance &mesh, const PointList &points,
                                         int threads, std::vector<double> *distances = nullptr,
                                         size_t max_samples = 0);

}  // namespace hf

#endif  // HFCORE_MESH_DISTANCE_H_
