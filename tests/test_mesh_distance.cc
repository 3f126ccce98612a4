// Exact point-to-mesh distance (hfcore/mesh_distance.h), the e_mesh fields of the metrics and
// their report by hfdraco_metrics.
#include "hfcore/mesh_distance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hfcore/metrics.h"
#include "util/surfaces.h"
#include "util/test_env.h"

namespace {

using hf::MeshFace;
using hf::PointList;
using hf::TriangleMesh;
using hf::TriangleMeshDistance;
using hf::Vec3;

TriangleMeshDistance BuildOrDie(const TriangleMesh &mesh) {
  hf::StatusOr<TriangleMeshDistance> built = TriangleMeshDistance::Build(mesh);
  EXPECT_TRUE(built.ok()) << built.status().message();
  return built.ok() ? std::move(built).value() : TriangleMeshDistance();
}

// The unit cube [0,1]^3, two triangles per side.
TriangleMesh Cube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto &q : quads) {
    m.faces.push_back({uint32_t(q[0]), uint32_t(q[1]), uint32_t(q[2])});
    m.faces.push_back({uint32_t(q[0]), uint32_t(q[2]), uint32_t(q[3])});
  }
  return m;
}

// A UV sphere: its vertices lie on the sphere and every quad is planar, so it is a convex
// polyhedron.
TriangleMesh UvSphere(double radius, int stacks, int slices) {
  TriangleMesh m;
  const double pi = std::acos(-1.0);
  m.vertices.emplace_back(0, 0, radius);
  for (int i = 1; i < stacks; ++i) {
    const double theta = pi * i / stacks;
    for (int j = 0; j < slices; ++j) {
      const double phi = 2 * pi * j / slices;
      m.vertices.emplace_back(radius * std::sin(theta) * std::cos(phi),
                              radius * std::sin(theta) * std::sin(phi), radius * std::cos(theta));
    }
  }
  m.vertices.emplace_back(0, 0, -radius);
  const uint32_t south = static_cast<uint32_t>(m.vertices.size() - 1);
  auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * slices + (j % slices)); };
  for (int j = 0; j < slices; ++j) {
    m.faces.push_back({0, ring(1, j), ring(1, j + 1)});
    m.faces.push_back({south, ring(stacks - 1, j + 1), ring(stacks - 1, j)});
    for (int i = 1; i + 1 < stacks; ++i) {
      m.faces.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.faces.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  return m;
}

// A height-field grid mesh over [0,1]^2 with n x n quads, z = amplitude * noise.
TriangleMesh GridMesh(int n, double amplitude, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return hftest::GridMesh(n + 1, 1.0 / n, [&](int, int) { return amplitude * u(rng); });
}

// Reference closest point, written independently of Ericson's region tests: the foot point on
// the plane if it lies inside the triangle (barycentric coordinates), else the nearest of the
// three edges (clamped segment projections).
double SegmentSquaredDistance(const Vec3 &p, const Vec3 &a, const Vec3 &b) {
  const Vec3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).squaredNorm();
}
double BruteForceSquaredDistance(const TriangleMesh &m, const Vec3 &p) {
  double best = std::numeric_limits<double>::infinity();
  for (const MeshFace &f : m.faces) {
    const Vec3 &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
    const Vec3 n = (b - a).cross(c - a);
    if (n.norm() <= 1e-14 * std::max({(b - a).squaredNorm(), (c - a).squaredNorm(),
                                       (c - b).squaredNorm()}))
      continue;
    const Vec3 nu = n.normalized();
    const Vec3 foot = p - (p - a).dot(nu) * nu;
    const double area = n.dot(nu);
    const double wa = (c - b).cross(foot - b).dot(nu) / area;
    const double wb = (a - c).cross(foot - c).dot(nu) / area;
    const double wc = (b - a).cross(foot - a).dot(nu) / area;
    double d;
    if (wa >= 0 && wb >= 0 && wc >= 0) {
      d = (p - foot).squaredNorm();
    } else {
      d = std::min({SegmentSquaredDistance(p, a, b), SegmentSquaredDistance(p, b, c),
                    SegmentSquaredDistance(p, c, a)});
    }
    best = std::min(best, d);
  }
  return best;
}

TEST(MeshDistance, CubeAtKnownOffsets) {
  const TriangleMesh cube = Cube();
  const TriangleMeshDistance mesh = BuildOrDie(cube);
  EXPECT_EQ(mesh.faces_used(), 12u);
  EXPECT_EQ(mesh.faces_skipped(), 0u);
  struct Case {
    Vec3 q;
    double expected;
    Vec3 closest;
  };
  const double d = 0.123;
  const Case cases[] = {
      {{0.3, 0.7, 1 + d}, d, {0.3, 0.7, 1}},         // above the top, inside one triangle
      {{0.5, 0.5, 1 + d}, d, {0.5, 0.5, 1}},         // on the diagonal between two triangles
      {{0.2, -d, 0.9}, d, {0.2, 0, 0.9}},            // in front of the y = 0 side
      {{0.25, 0.5, 0.5}, 0.25, {0, 0.5, 0.5}},       // inside: the nearest side x = 0
      {{1.3, 0.5, 1.4}, 0.5, {1, 0.5, 1}},           // beyond the edge x = 1, z = 1
      {{-0.2, -0.3, -0.6}, std::sqrt(0.49), {0, 0, 0}},  // beyond the corner 0
      {{0.6, 0.4, 1e-9}, 1e-9, {0.6, 0.4, 0}},       // very close
      {{0.6, 0.4, 0}, 0.0, {0.6, 0.4, 0}},           // on the surface
  };
  for (const Case &c : cases) {
    EXPECT_NEAR(mesh.Distance(c.q), c.expected, 1e-12) << c.q.transpose();
    const hf::MeshClosestPoint closest = mesh.ClosestPoint(c.q);
    EXPECT_NEAR((closest.point - c.closest).norm(), 0.0, 1e-12) << c.q.transpose();
    EXPECT_LT(closest.face, 12u);
  }
  // A far query lands on the same closest point as a brute-force search.
  const Vec3 far(40.0, -7.0, 3.0);
  EXPECT_NEAR(mesh.SquaredDistance(far), BruteForceSquaredDistance(cube, far), 1e-9);
  EXPECT_NEAR(mesh.Distance(far), (far - Vec3(1, 0, 1)).norm(), 1e-12);
}

TEST(MeshDistance, FacetedSphereAlongFaceNormalsAndInside) {
  const double radius = 2.0;
  const TriangleMesh sphere = UvSphere(radius, 24, 48);
  const TriangleMeshDistance mesh = BuildOrDie(sphere);
  ASSERT_EQ(mesh.faces_used(), sphere.faces.size());
  // Outward unit normal n_f and plane offset h_f = n_f · v of every face.
  std::vector<Vec3> normals;
  std::vector<double> offsets;
  for (const MeshFace &f : sphere.faces) {
    const Vec3 &a = sphere.vertices[f[0]], &b = sphere.vertices[f[1]], &c = sphere.vertices[f[2]];
    Vec3 n = (b - a).cross(c - a).normalized();
    if (n.dot(a + b + c) < 0) n = -n;
    normals.push_back(n);
    offsets.push_back(n.dot(a));
  }
  double max_error = 0.0;
  for (size_t f = 0; f < sphere.faces.size(); f += 7) {
    const MeshFace &face = sphere.faces[f];
    const Vec3 centroid =
        (sphere.vertices[face[0]] + sphere.vertices[face[1]] + sphere.vertices[face[2]]) / 3.0;
    // Outside a convex polyhedron, along a face normal from a point of the face: the distance
    // is the offset along the normal.
    for (double t : {1e-6, 0.01, 0.3}) {
      max_error = std::max(max_error, std::abs(mesh.Distance(centroid + t * normals[f]) - t));
    }
    // Inside: the distance to the boundary of a convex polyhedron is min_f (h_f - n_f · q).
    const Vec3 inside = 0.8 * centroid;
    double expected = std::numeric_limits<double>::infinity();
    for (size_t g = 0; g < normals.size(); ++g)
      expected = std::min(expected, offsets[g] - normals[g].dot(inside));
    max_error = std::max(max_error, std::abs(mesh.Distance(inside) - expected));
  }
  EXPECT_LT(max_error, 1e-12);
  // Along a vertex direction the vertex, which lies on the sphere, is the closest point.
  const Vec3 vertex = sphere.vertices[100];
  EXPECT_NEAR(mesh.Distance(vertex * ((radius + 0.5) / radius)), 0.5, 1e-12);
  // The centre is at the inradius of the faceted sphere: below the radius, by at most the
  // sagitta of the coarsest face.
  double inradius = std::numeric_limits<double>::infinity();
  for (double h : offsets) inradius = std::min(inradius, h);
  EXPECT_NEAR(mesh.Distance(Vec3::Zero()), inradius, 1e-12);
  EXPECT_LT(inradius, radius);
  EXPECT_GT(inradius, radius * std::cos(std::acos(-1.0) / 24));
}

TEST(MeshDistance, PointBeyondAnOpenBorderMeasuresToTheBorder) {
  // The open square [0,1]^2 of z = 0 as 4 x 4 quads: no surface beyond its border.
  const TriangleMesh square = GridMesh(4, 0.0, 1);
  const TriangleMeshDistance mesh = BuildOrDie(square);
  EXPECT_NEAR(mesh.Distance(Vec3(1.5, 0.5, 0.2)), std::sqrt(0.25 + 0.04), 1e-12);  // edge x = 1
  EXPECT_NEAR(mesh.Distance(Vec3(0.5, -0.3, 0.0)), 0.3, 1e-12);                  // in plane
  EXPECT_NEAR(mesh.Distance(Vec3(1.3, -0.4, 0.1)), std::sqrt(0.09 + 0.16 + 0.01), 1e-12);
  EXPECT_NEAR(mesh.Distance(Vec3(0.37, 0.61, -0.2)), 0.2, 1e-12);  // inside: plane distance
  const hf::MeshClosestPoint corner = mesh.ClosestPoint(Vec3(-1, 2, 1));
  EXPECT_NEAR((corner.point - Vec3(0, 1, 0)).norm(), 0.0, 1e-12);
  // Beyond the border (edge and corner regions) vs above the inside, interior edges included.
  EXPECT_TRUE(corner.beyond_border);
  EXPECT_TRUE(mesh.ClosestPoint(Vec3(1.5, 0.5, 0.2)).beyond_border);
  EXPECT_TRUE(mesh.ClosestPoint(Vec3(0.4, -0.01, -0.3)).beyond_border);
  EXPECT_FALSE(mesh.ClosestPoint(Vec3(0.37, 0.61, -0.2)).beyond_border);
  EXPECT_FALSE(mesh.ClosestPoint(Vec3(0.25, 0.6, 0.1)).beyond_border);  // above an interior edge
  EXPECT_FALSE(mesh.ClosestPoint(Vec3(0.5, 0.5, 0.1)).beyond_border);   // above an interior vertex
  EXPECT_FALSE(mesh.ClosestPoint(Vec3(0.6, 0.99, 0.1)).beyond_border);  // above, near the border
  EXPECT_FALSE(mesh.ClosestPoint(Vec3(0.5, 1.0, 0.1)).beyond_border);   // straight above it
  EXPECT_FALSE(mesh.ClosestPoint(Vec3(1.0, 1.0, -0.1)).beyond_border);  // below the corner
  EXPECT_FALSE(mesh.ClosestPoint(Vec3(1.0, 0.3, 0.0)).beyond_border);   // on the border
  EXPECT_TRUE(mesh.ClosestPoint(Vec3(1.0 + 1e-6, 0.3, 0.2)).beyond_border);  // just past it
  // A closed mesh has no border.
  const TriangleMeshDistance cube = BuildOrDie(Cube());
  for (const Vec3 &q : {Vec3(2, 2, 2), Vec3(0.5, 1.5, 0.5), Vec3(1.2, 0.5, -0.3)})
    EXPECT_FALSE(cube.ClosestPoint(q).beyond_border) << q.transpose();
}

TEST(MeshDistance, DegenerateFacesAreSkippedAndBadMeshesRefused) {
  TriangleMesh m = GridMesh(2, 0.0, 1);  // 9 vertices, 8 faces
  const size_t good = m.faces.size();
  // A repeated index, three collinear vertices far from the square, and coincident vertices.
  m.vertices.emplace_back(5, 5, 5);
  m.vertices.emplace_back(6, 6, 6);
  m.vertices.emplace_back(7, 7, 7);
  m.vertices.emplace_back(5, 5, 5);
  m.faces.push_back({0, 1, 1});
  m.faces.push_back({9, 10, 11});
  m.faces.push_back({9, 12, 10});
  m.faces.push_back({9, 12, 12});
  const TriangleMeshDistance mesh = BuildOrDie(m);
  EXPECT_EQ(mesh.faces_used(), good);
  EXPECT_EQ(mesh.faces_skipped(), 4u);
  // On the skipped segment: the distance is to the square, not 0.
  EXPECT_NEAR(mesh.Distance(Vec3(6, 6, 6)), (Vec3(6, 6, 6) - Vec3(1, 1, 0)).norm(), 1e-12);

  // Only degenerate faces, or none: an empty mesh, infinitely far.
  TriangleMesh only_degenerate;
  only_degenerate.vertices = {Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(2, 2, 2)};
  only_degenerate.faces = {{0, 1, 2}, {0, 0, 1}};
  const TriangleMeshDistance empty = BuildOrDie(only_degenerate);
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.faces_skipped(), 2u);
  EXPECT_TRUE(std::isinf(empty.Distance(Vec3(0, 0, 0))));
  EXPECT_TRUE(BuildOrDie(TriangleMesh()).empty());

  TriangleMesh out_of_range = GridMesh(1, 0.0, 1);
  out_of_range.faces.push_back({0, 1, 4});
  hf::StatusOr<TriangleMeshDistance> bad = TriangleMeshDistance::Build(out_of_range);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), hf::Status::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("face 2 has vertex index 4 out of range (4 vertices)"),
            std::string::npos)
      << bad.status().message();

  TriangleMesh with_nan = GridMesh(1, 0.0, 1);
  with_nan.vertices[3].z() = std::numeric_limits<double>::quiet_NaN();
  bad = TriangleMeshDistance::Build(with_nan);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("vertex 3 has a non-finite coordinate"), std::string::npos);

  // A non-finite query is NaN, not a wrong number.
  EXPECT_TRUE(std::isnan(mesh.SquaredDistance(Vec3(0, std::nan(""), 0))));
}

// Line crossings: a line through the cube crosses two opposite sides at the expected t, with
// the faces' winding normals; the t range cuts; a line through a shared edge is not lost; a
// line in a face's plane or outside the cube, and a non-finite one, cross nothing.
TEST(MeshDistance, LineHitsFindTheCrossings) {
  const TriangleMeshDistance cube = BuildOrDie(Cube());
  std::vector<TriangleMeshDistance::LineHit> hits;
  cube.LineHits(Vec3(0.3, 0.6, -1.0), Vec3(0, 0, 1), -10.0, 10.0, &hits);
  ASSERT_EQ(hits.size(), 2u);
  std::sort(hits.begin(), hits.end(),
            [](const auto &a, const auto &b) { return a.t < b.t; });
  EXPECT_NEAR(hits[0].t, 1.0, 1e-12);  // z = 0
  EXPECT_NEAR(hits[1].t, 2.0, 1e-12);  // z = 1
  EXPECT_NEAR(std::abs(hits[0].normal.z()), 1.0, 1e-12);
  EXPECT_NEAR(hits[0].normal.dot(hits[1].normal), -1.0, 1e-12);  // the cube's faces are wound
                                                                  // consistently: opposite sides
  hits.clear();
  cube.LineHits(Vec3(0.3, 0.6, -1.0), Vec3(0, 0, 1), 1.5, 10.0, &hits);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NEAR(hits[0].t, 2.0, 1e-12);

  // Along the diagonal of the bottom side (the edge its two triangles share).
  hits.clear();
  cube.LineHits(Vec3(0.5, 0.5, 2.0), Vec3(0, 0, -1), 0.0, 10.0, &hits);
  ASSERT_GE(hits.size(), 2u);
  for (const auto &h : hits) EXPECT_TRUE(std::abs(h.t - 1.0) < 1e-12 || std::abs(h.t - 2.0) < 1e-12);

  hits.clear();
  cube.LineHits(Vec3(-1.0, 0.5, 0.0), Vec3(1, 0, 0), -10.0, 10.0, &hits);  // in the plane z = 0
  for (const auto &h : hits) EXPECT_FALSE(std::abs(h.normal.z()) > 0.5) << h.t;
  hits.clear();
  cube.LineHits(Vec3(2.0, 2.0, -1.0), Vec3(0, 0, 1), -10.0, 10.0, &hits);
  EXPECT_TRUE(hits.empty());
  cube.LineHits(Vec3(0.5, std::nan(""), 0.0), Vec3(0, 0, 1), -10.0, 10.0, &hits);
  EXPECT_TRUE(hits.empty());
  TriangleMeshDistance().LineHits(Vec3(0, 0, 0), Vec3(0, 0, 1), -1.0, 1.0, &hits);
  EXPECT_TRUE(hits.empty());
}

TEST(MeshDistance, AgreesWithBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Random triangles of all shapes and sizes (slivers included), overlapping.
  TriangleMesh soup;
  for (int t = 0; t < 400; ++t) {
    const Vec3 centre(u(rng), u(rng), u(rng));
    const double size = 0.3 * u(rng) * u(rng);
    for (int k = 0; k < 3; ++k)
      soup.vertices.push_back(centre + size * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
    soup.faces.push_back({uint32_t(3 * t), uint32_t(3 * t + 1), uint32_t(3 * t + 2)});
  }
  // A rough height field, queried near its surface where pruning matters most.
  const TriangleMesh grid = GridMesh(30, 0.01, 3);
  // The same grid in float coordinates, which the structure then stores as floats.
  TriangleMesh float_grid = grid;
  for (Vec3 &v : float_grid.vertices) v = v.cast<float>().cast<double>();
  for (const TriangleMesh *m : std::vector<const TriangleMesh *>{&soup, &grid, &float_grid}) {
    const TriangleMeshDistance mesh = BuildOrDie(*m);
    double max_error = 0.0;
    for (int i = 0; i < 3000; ++i) {
      const Vec3 q = m != &soup ? Vec3(1.2 * u(rng) - 0.1, 1.2 * u(rng) - 0.1, 0.04 * (u(rng) - 0.5))
                                : Vec3(1.6 * u(rng) - 0.3, 1.6 * u(rng) - 0.3, 1.6 * u(rng) - 0.3);
      const double expected = BruteForceSquaredDistance(*m, q);
      const hf::MeshClosestPoint closest = mesh.ClosestPoint(q);
      max_error = std::max(max_error, std::abs(std::sqrt(closest.sq_distance) - std::sqrt(expected)));
      // The reported face and point are consistent with the distance.
      const MeshFace &f = m->faces[closest.face];
      TriangleMesh one;
      one.vertices = {m->vertices[f[0]], m->vertices[f[1]], m->vertices[f[2]]};
      one.faces = {{0, 1, 2}};
      EXPECT_NEAR(BruteForceSquaredDistance(one, q), closest.sq_distance, 1e-12);
      EXPECT_NEAR((q - closest.point).squaredNorm(), closest.sq_distance, 1e-12);
    }
    EXPECT_LT(max_error, 1e-12) << (m == &soup ? "soup" : m == &grid ? "grid" : "float grid");
  }
}

// Without face indices the distances, points, border flags and line hits are the same; only
// the face a result names is gone.
TEST(MeshDistance, DroppedFaceIndicesChangeNothingElse) {
  TriangleMesh open = GridMesh(20, 0.05, 2);
  const TriangleMeshDistance kept = BuildOrDie(open);
  auto dropped_or = TriangleMeshDistance::Build(open.vertices, open.faces, 0,
                                                TriangleMeshDistance::FaceIndices::kDropped);
  ASSERT_TRUE(dropped_or.ok()) << dropped_or.status().message();
  const TriangleMeshDistance &dropped = dropped_or.value();
  EXPECT_EQ(dropped.faces_used(), kept.faces_used());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  int beyond = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec3 q(u(rng), u(rng), 0.1 * u(rng));
    const hf::MeshClosestPoint a = kept.ClosestPoint(q), b = dropped.ClosestPoint(q);
    EXPECT_EQ(a.sq_distance, b.sq_distance);
    EXPECT_EQ(a.point, b.point);
    EXPECT_EQ(a.beyond_border, b.beyond_border);
    EXPECT_LT(a.face, open.faces.size());
    EXPECT_EQ(b.face, TriangleMeshDistance::kNoFace);
    beyond += b.beyond_border;
  }
  EXPECT_GT(beyond, 0);  // the queries reach past the grid's open border
  std::vector<TriangleMeshDistance::LineHit> hits_kept, hits_dropped;
  kept.LineHits(Vec3(0.33, 0.41, -1.0), Vec3(0, 0, 1), -10.0, 10.0, &hits_kept);
  dropped.LineHits(Vec3(0.33, 0.41, -1.0), Vec3(0, 0, 1), -10.0, 10.0, &hits_dropped);
  ASSERT_EQ(hits_kept.size(), hits_dropped.size());
  ASSERT_FALSE(hits_dropped.empty());
  for (size_t i = 0; i < hits_kept.size(); ++i) {
    EXPECT_EQ(hits_kept[i].t, hits_dropped[i].t);
    EXPECT_EQ(hits_dropped[i].face, TriangleMeshDistance::kNoFace);
  }
}

TEST(MeshDistance, MeasureIsDeterministicAcrossThreadCounts) {
  const TriangleMeshDistance mesh = BuildOrDie(GridMesh(60, 0.02, 5));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  PointList points(20000);
  for (Vec3 &p : points) p = Vec3(u(rng), u(rng), 0.1 * u(rng));
  std::vector<double> d1, d2, d3;
  const hf::PointsToMeshDistance one = hf::MeasurePointsToMesh(mesh, points, 1, &d1);
  const hf::PointsToMeshDistance two = hf::MeasurePointsToMesh(mesh, points, 2, &d2);
  const hf::PointsToMeshDistance three = hf::MeasurePointsToMesh(mesh, points, 3, &d3);
  EXPECT_EQ(one.samples, points.size());
  EXPECT_GT(one.rms, 0.0);
  EXPECT_EQ(one.rms, two.rms);
  EXPECT_EQ(one.rms, three.rms);
  EXPECT_EQ(one.max, two.max);
  EXPECT_EQ(one.max, three.max);
  EXPECT_EQ(d1, d2);
  EXPECT_EQ(d1, d3);
  double sum = 0.0, max = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(d1[i], mesh.Distance(points[i]));
    sum += d1[i] * d1[i];
    max = std::max(max, d1[i]);
  }
  EXPECT_NEAR(one.rms, std::sqrt(sum / points.size()), 1e-15);
  EXPECT_EQ(one.max, max);
  // Subsampling: every 4th point when at most 5000 samples are asked for.
  std::vector<double> sub;
  const hf::PointsToMeshDistance strided = hf::MeasurePointsToMesh(mesh, points, 2, &sub, 5000);
  EXPECT_EQ(strided.samples, 5000u);
  ASSERT_EQ(sub.size(), 5000u);
  EXPECT_EQ(sub[3], d1[12]);
  // A non-finite point spoils both figures rather than vanishing from the maximum.
  PointList with_nan = points;
  with_nan[100].y() = std::nan("");
  const hf::PointsToMeshDistance spoiled = hf::MeasurePointsToMesh(mesh, with_nan, 2);
  EXPECT_TRUE(std::isnan(spoiled.rms));
  EXPECT_TRUE(std::isnan(spoiled.max));
  // No points, or no faces.
  EXPECT_EQ(hf::MeasurePointsToMesh(mesh, PointList(), 2).samples, 0u);
  EXPECT_TRUE(std::isinf(hf::MeasurePointsToMesh(TriangleMeshDistance(), points, 2).rms));
}

TEST(MeshDistance, HierarchyIsTheSameForAnyThreadCount) {
  // 80,000 faces: large enough for the parallel build. On a grid many queries are equidistant
  // from two faces (shared edges and vertices); the same tree reports the same one.
  const TriangleMesh grid = GridMesh(200, 0.001, 9);
  const TriangleMeshDistance one = BuildOrDie(grid);
  hf::StatusOr<TriangleMeshDistance> three = TriangleMeshDistance::Build(grid, 3);
  hf::StatusOr<TriangleMeshDistance> one_thread = TriangleMeshDistance::Build(grid, 1);
  ASSERT_TRUE(three.ok());
  ASSERT_TRUE(one_thread.ok());
  std::mt19937 rng(13);
  std::uniform_int_distribution<int> cell(0, 200);
  std::uniform_real_distribution<double> u(-0.05, 1.05);
  for (int i = 0; i < 5000; ++i) {
    // Half on grid vertices and edges (ties), half anywhere.
    const Vec3 q = i % 2 ? Vec3(cell(rng) / 200.0, (cell(rng) + 0.5 * (i % 4 == 1)) / 200.0, 0.01)
                         : Vec3(u(rng), u(rng), 0.1 * u(rng));
    const hf::MeshClosestPoint a = one.ClosestPoint(q), b = three.value().ClosestPoint(q),
                               c = one_thread.value().ClosestPoint(q);
    ASSERT_EQ(a.face, b.face) << q.transpose();
    ASSERT_EQ(a.face, c.face) << q.transpose();
    ASSERT_EQ(a.sq_distance, b.sq_distance);
    ASSERT_EQ(a.point, b.point);
  }
}

// --- Metrics ---

// A sampled cube [0,1]^3 moved outwards along its normals by d: every decoded point is at d
// from the cube mesh.
TEST(MeshMetrics, CubeShiftedAlongNormals) {
  const double d = 0.002;
  const hftest::SampledSurface box = hftest::SampleBox(Vec3(0, 0, 0), Vec3(1, 1, 1), 0.02);
  PointList decoded = box.points;
  for (size_t i = 0; i < decoded.size(); ++i) decoded[i] += d * box.normals[i];
  const TriangleMesh cube = Cube();
  hf::MetricsOptions options;
  options.original_mesh = &cube;
  const hf::StatusOr<hf::GeometryErrors> result =
      hf::ComputeGeometryErrors(box.points, decoded, options);
  ASSERT_TRUE(result.ok()) << result.status().message();
  const hf::GeometryErrors &e = result.value();
  ASSERT_TRUE(e.has_mesh);
  EXPECT_EQ(e.mesh_faces, 12u);
  EXPECT_EQ(e.e_mesh_border_points, 0u);  // a closed mesh
  EXPECT_EQ(e.e_mesh_border_fraction, 0.0);
  EXPECT_NEAR(e.e_mesh_rms, d, 1e-12);
  EXPECT_NEAR(e.e_mesh_max, d, 1e-12);
  EXPECT_EQ(e.e_mesh_sym, std::max(e.e_mesh_rms, e.e_mesh_reverse));
  // The reverse term measures the original points themselves (they lie on the mesh), not
  // their MLS projections: the raw-sample MLS term.
  hf::MetricsOptions raw = options;
  raw.mls_sampling = hf::MlsSampling::kRawPoints;
  const hf::StatusOr<hf::GeometryErrors> raw_result =
      hf::ComputeGeometryErrors(box.points, decoded, raw);
  ASSERT_TRUE(raw_result.ok());
  EXPECT_EQ(e.e_mesh_reverse, raw_result.value().rms_original_to_decoded);
  EXPECT_EQ(raw_result.value().e_mesh_reverse, e.e_mesh_reverse);
  EXPECT_GT(e.e_mesh_reverse, 0.5 * d);
  EXPECT_NEAR(e.e_mesh_reverse_units, e.e_mesh_reverse / (1e-4 * e.bbox_diagonal), 1e-9);
  const double unit = 1e-4 * e.bbox_diagonal;
  EXPECT_NEAR(e.e_mesh_rms_units, e.e_mesh_rms / unit, 1e-9);
  EXPECT_NEAR(e.e_mesh_max_units, e.e_mesh_max / unit, 1e-9);
  EXPECT_NEAR(e.e_mesh_sym_units, e.e_mesh_sym / unit, 1e-9);
  EXPECT_NEAR(e.e_mesh_rms_psnr, 20 * std::log10(e.bbox_diagonal / e.e_mesh_rms), 1e-9);
  EXPECT_NEAR(e.e_mesh_sym_psnr, 20 * std::log10(e.bbox_diagonal / e.e_mesh_sym), 1e-9);

  // A prebuilt mesh gives the same figures; without the MLS terms the reverse term is still
  // computed for e_mesh_sym.
  const TriangleMeshDistance built = BuildOrDie(cube);
  hf::MetricsOptions prebuilt;
  prebuilt.original_mesh_distance = &built;
  prebuilt.compute_mls = false;
  const hf::StatusOr<hf::GeometryErrors> again =
      hf::ComputeGeometryErrors(box.points, decoded, prebuilt);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.value().e_mesh_rms, e.e_mesh_rms);
  EXPECT_EQ(again.value().e_mesh_sym, e.e_mesh_sym);
  EXPECT_EQ(again.value().e_rms, 0.0);
}

// A decoded sheet that runs past the border of an open original: the MLS error of the
// original extrapolates there and hardly sees it, the mesh error does.
TEST(MeshMetrics, OvershootPastAnOpenBorderIsSeen) {
  const TriangleMesh square = GridMesh(10, 0.0, 1);
  const PointList original = hftest::SamplePlane(1.0, 0.02, 0.0).points;
  PointList decoded = original;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 50; ++j) decoded.emplace_back(1.02 + 0.02 * i, 0.01 + 0.02 * j, 0.0);
  hf::MetricsOptions options;
  options.original_mesh = &square;
  const hf::StatusOr<hf::GeometryErrors> result =
      hf::ComputeGeometryErrors(original, decoded, options);
  ASSERT_TRUE(result.ok()) << result.status().message();
  const hf::GeometryErrors &e = result.value();
  ASSERT_TRUE(e.has_mesh);
  EXPECT_NEAR(e.e_mesh_max, 0.10, 1e-9);
  double sum = 0;
  for (int i = 0; i < 5; ++i) sum += 50 * std::pow(0.02 + 0.02 * i, 2);
  EXPECT_NEAR(e.e_mesh_rms, std::sqrt(sum / decoded.size()), 1e-6);
  EXPECT_GT(e.e_mesh_rms, 10 * e.e_rms);
  // All of it from the 250 points beyond the border (the others lie on the mesh).
  EXPECT_EQ(e.e_mesh_border_points, 250u);
  EXPECT_EQ(e.e_mesh_border_fraction, 1.0);
}

TEST(MeshMetrics, MeshWithoutFacesFallsBack) {
  const PointList plane = hftest::SamplePlane(1.0, 0.02, 0.0).points;
  PointList shifted = plane;
  for (Vec3 &p : shifted) p.z() += 0.001;
  TriangleMesh no_faces;
  no_faces.vertices = plane;
  hf::MetricsOptions options;
  options.original_mesh = &no_faces;
  const hf::StatusOr<hf::GeometryErrors> with = hf::ComputeGeometryErrors(plane, shifted, options);
  const hf::StatusOr<hf::GeometryErrors> without = hf::ComputeGeometryErrors(plane, shifted);
  ASSERT_TRUE(with.ok()) << with.status().message();
  ASSERT_TRUE(without.ok());
  EXPECT_FALSE(with.value().has_mesh);
  EXPECT_EQ(with.value().e_mesh_rms, 0.0);
  EXPECT_EQ(with.value().e_mesh_sym, 0.0);
  EXPECT_EQ(with.value().e_rms, without.value().e_rms);
  EXPECT_EQ(with.value().d1_rms, without.value().d1_rms);

  // A malformed mesh is an error, not a silent fallback.
  TriangleMesh bad = GridMesh(1, 0.0, 1);
  bad.faces.push_back({0, 1, 7});
  options.original_mesh = &bad;
  const hf::StatusOr<hf::GeometryErrors> refused = hf::ComputeGeometryErrors(plane, shifted, options);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("original mesh face 2"), std::string::npos)
      << refused.status().message();
}

// --- The tool ---

std::string AsciiPly(const TriangleMesh &m) {
  std::string out = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(m.vertices.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\n";
  if (!m.faces.empty()) {
    out += "element face " + std::to_string(m.faces.size()) +
           "\nproperty list uchar int vertex_indices\n";
  }
  out += "end_header\n";
  char line[128];
  for (const Vec3 &p : m.vertices) {
    std::snprintf(line, sizeof(line), "%.9g %.9g %.9g\n", p.x(), p.y(), p.z());
    out += line;
  }
  for (const MeshFace &f : m.faces) out += "3 " + std::to_string(f[0]) + " " +
                                           std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  return out;
}

double JsonValue(const std::string &json, const std::string &key) {
  const size_t at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return std::nan("");
  return std::stod(json.substr(at + key.size() + 4));
}

TEST(MeshMetricsTool, ReportsMeshErrorForMeshInput) {
  const std::string tool = hftest::ToolPath("hfdraco_metrics");
  if (!hftest::FileExists(tool)) GTEST_SKIP() << "hfdraco_metrics not built";
  const std::string dir = hftest::TempDir("mesh_metrics_tool");
  const TriangleMesh grid = GridMesh(40, 0.0, 1);
  TriangleMesh shifted;
  for (const Vec3 &p : grid.vertices) shifted.vertices.push_back(p + Vec3(0, 0, 0.002));
  TriangleMesh points_only;
  points_only.vertices = grid.vertices;
  hftest::WriteFileBytes(dir + "/mesh.ply", AsciiPly(grid));
  hftest::WriteFileBytes(dir + "/points.ply", AsciiPly(points_only));
  hftest::WriteFileBytes(dir + "/decoded.ply", AsciiPly(shifted));

  const hftest::CommandResult json =
      hftest::RunCommand(tool + " -json " + dir + "/mesh.ply " + dir + "/decoded.ply");
  ASSERT_EQ(json.exit_code, 0) << json.output;
  EXPECT_NE(json.output.find("\"has_mesh\": true"), std::string::npos) << json.output;
  EXPECT_NEAR(JsonValue(json.output, "e_mesh_rms"), 0.002, 1e-7);  // float32 coordinates
  EXPECT_NEAR(JsonValue(json.output, "e_mesh_max"), 0.002, 1e-7);
  EXPECT_EQ(JsonValue(json.output, "mesh_faces"), 3200.0);
  EXPECT_EQ(JsonValue(json.output, "e_mesh_border_points"), 0.0);  // above the border is not past it
  const double sym = JsonValue(json.output, "e_mesh_sym");
  EXPECT_EQ(sym, std::max(JsonValue(json.output, "e_mesh_rms"),
                          JsonValue(json.output, "e_mesh_reverse")));
  const hftest::CommandResult raw = hftest::RunCommand(tool + " -json -raw_points " + dir +
                                                       "/mesh.ply " + dir + "/decoded.ply");
  ASSERT_EQ(raw.exit_code, 0) << raw.output;
  EXPECT_EQ(JsonValue(json.output, "e_mesh_reverse"),
            JsonValue(raw.output, "rms_original_to_decoded"));
  const double diagonal = JsonValue(json.output, "bbox_diagonal");
  EXPECT_NEAR(JsonValue(json.output, "e_mesh_sym_units"), sym / (1e-4 * diagonal), 1e-6);
  EXPECT_NEAR(JsonValue(json.output, "e_mesh_sym_psnr"), 20 * std::log10(diagonal / sym), 1e-6);
  EXPECT_EQ(json.output.find('\n'), json.output.size() - 1);  // still one line

  const hftest::CommandResult report =
      hftest::RunCommand(tool + " " + dir + "/mesh.ply " + dir + "/decoded.ply");
  ASSERT_EQ(report.exit_code, 0) << report.output;
  EXPECT_NE(report.output.find("e_mesh_sym"), std::string::npos) << report.output;

  // The same vertices without faces: no mesh figures, and a note saying why.
  const hftest::CommandResult no_faces =
      hftest::RunCommand(tool + " -json " + dir + "/points.ply " + dir + "/decoded.ply");
  ASSERT_EQ(no_faces.exit_code, 0) << no_faces.output;
  EXPECT_NE(no_faces.output.find("\"has_mesh\": false"), std::string::npos) << no_faces.output;
  EXPECT_EQ(no_faces.output.find("\"e_mesh_rms\""), std::string::npos);
  EXPECT_EQ(JsonValue(no_faces.output, "e_rms"), JsonValue(json.output, "e_rms"));
  const hftest::CommandResult no_faces_report =
      hftest::RunCommand(tool + " " + dir + "/points.ply " + dir + "/decoded.ply");
  ASSERT_EQ(no_faces_report.exit_code, 0);
  EXPECT_NE(no_faces_report.output.find("no faces"), std::string::npos) << no_faces_report.output;
}

// hfdraco_bench's e_mesh_sym column equals what hfdraco_metrics reports for the same encoding,
// and is left out for an input without faces.
TEST(MeshMetricsTool, BenchHasMeshColumn) {
  const std::string bench = hftest::ToolPath("hfdraco_bench");
  const std::string encoder = hftest::ToolPath("hfdraco_encoder");
  const std::string metrics = hftest::ToolPath("hfdraco_metrics");
  if (!hftest::FileExists(bench) || !hftest::FileExists(encoder) || !hftest::FileExists(metrics))
    GTEST_SKIP() << "hfdraco_bench, hfdraco_encoder or hfdraco_metrics not built";
  const std::string dir = hftest::TempDir("mesh_bench_tool");
  const TriangleMesh grid = GridMesh(40, 0.01, 3);
  TriangleMesh points_only;
  points_only.vertices = grid.vertices;
  hftest::WriteFileBytes(dir + "/mesh.ply", AsciiPly(grid));
  hftest::WriteFileBytes(dir + "/points.ply", AsciiPly(points_only));
  const std::string flags = " -codecs kd_tree -qp 8:8 -runs 1 -no_memory -threads 2";

  const hftest::CommandResult run =
      hftest::RunCommand(bench + " -i " + dir + "/mesh.ply" + flags + " -csv " + dir + "/m.csv");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("e_mesh_sym"), std::string::npos) << run.output;
  const std::string csv = hftest::ReadFileBytes(dir + "/m.csv");
  const std::string header = "codec,params,bytes,bpp,e_rms_1e-4dB,psnr_db,e_mesh_sym_1e-4dB,";
  ASSERT_EQ(csv.compare(0, header.size(), header), 0) << csv;
  // Row: kd_tree,qp=8 cl=7,<bytes>,<bpp>,<e_rms>,<psnr>,<e_mesh_sym>,...
  const size_t row = csv.find("\nkd_tree,");
  ASSERT_NE(row, std::string::npos) << csv;
  size_t at = row + 1;
  for (int field = 0; field < 6; ++field) at = csv.find(',', at) + 1;
  const double bench_sym = std::stod(csv.substr(at));
  EXPECT_GT(bench_sym, 1.0);  // 8-bit quantization of a rough grid: several units

  const hftest::CommandResult encoded = hftest::RunCommand(
      encoder + " -i " + dir + "/mesh.ply -point_cloud -method kd_tree -qp 8 -cl 7 -o " + dir +
      "/kd.drc");
  ASSERT_EQ(encoded.exit_code, 0) << encoded.output;
  const hftest::CommandResult measured =
      hftest::RunCommand(metrics + " -json " + dir + "/mesh.ply " + dir + "/kd.drc");
  ASSERT_EQ(measured.exit_code, 0) << measured.output;
  EXPECT_NEAR(bench_sym, JsonValue(measured.output, "e_mesh_sym_units"), 1e-5);

  const hftest::CommandResult no_faces =
      hftest::RunCommand(bench + " -i " + dir + "/points.ply" + flags + " -csv " + dir + "/p.csv");
  ASSERT_EQ(no_faces.exit_code, 0) << no_faces.output;
  EXPECT_NE(no_faces.output.find("no e_mesh_sym column"), std::string::npos) << no_faces.output;
  EXPECT_EQ(hftest::ReadFileBytes(dir + "/p.csv").find("e_mesh"), std::string::npos);
}

}  // namespace
