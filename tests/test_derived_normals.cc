// hf::DeriveNormals: normals of the decoded points from the decoded height fields (grid points)
// and from the grid points around them (layer points). Planes give the analytic normal exactly,
// a sphere cap its radial direction, odd masks finite unit normals, layer points the sign of
// the patch next to them; the result does not depend on the thread count.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "hfcore/geometry/derived_normals.h"
#include "hfcore/patch.h"

namespace {

using hf::Vec3;

constexpr double kPi = 3.14159265358979323846;

// A frame turned off the coordinate axes (orthonormal, right-handed), n = the third column.
hf::PatchFrame RotatedFrame(int width, int height, double cell_size, double angle,
                            const Vec3 &axis) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  hf::PatchFrame f;
  f.origin = Vec3(0.7, -1.3, 2.1);
  f.u = r.col(0);
  f.v = r.col(1);
  f.n = r.col(2);
  f.cell_size = cell_size;
  f.width = width;
  f.height = height;
  return f;
}

// Every cell masked, height = height_of(a, b) with a, b the metric cell-centre coordinates.
hf::Patch FullPatch(const hf::PatchFrame &f,
                    const std::function<double(double, double)> &height_of) {
  hf::Patch patch;
  patch.frame = f;
  patch.mask.assign(f.cell_count(), 1);
  patch.heights.assign(f.cell_count(), 0.0);
  for (int j = 0; j < f.height; ++j) {
    for (int i = 0; i < f.width; ++i) {
      patch.heights[f.CellIndex(i, j)] =
          height_of((i + 0.5) * f.cell_size, (j + 0.5) * f.cell_size);
    }
  }
  return patch;
}

// Masked cells (i, j) in ReconstructPoints order.
std::vector<std::pair<int, int>> MaskedCells(const hf::Patch &patch) {
  std::vector<std::pair<int, int>> cells;
  for (int j = 0; j < patch.frame.height; ++j) {
    for (int i = 0; i < patch.frame.width; ++i) {
      if (patch.mask[patch.frame.CellIndex(i, j)]) cells.emplace_back(i, j);
    }
  }
  return cells;
}

hf::PointList Derive(const hf::PatchSet &set, const hf::PointList &layer, int threads) {
  auto normals = hf::DeriveNormals(set, layer, threads);
  EXPECT_TRUE(normals.ok()) << normals.status().message();
  if (!normals.ok()) return {};
  EXPECT_EQ(normals.value().size(), set.MaskedCount() + layer.size());
  return normals.value();
}

double AngleDegrees(const Vec3 &a, const Vec3 &b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / kPi;
}

TEST(DerivedNormals, PlaneGivesTheAnalyticNormalInEveryCell) {
  const double slope_a = 0.37, slope_b = -1.21;
  const hf::PatchFrame f = RotatedFrame(9, 7, 0.05, 0.83, Vec3(1.0, -2.0, 0.5));
  hf::PatchSet set;
  set.patches.push_back(
      FullPatch(f, [&](double a, double b) { return slope_a * a + slope_b * b + 0.4; }));
  // A second patch with an L-shaped support, two cells wide: its border cells along the inner
  // corner are one-sided in one axis and central in the other.
  hf::Patch l_shape = FullPatch(f, [&](double a, double b) { return slope_a * a + slope_b * b; });
  for (int j = 2; j < f.height; ++j) {
    for (int i = 2; i < f.width; ++i) {
      l_shape.mask[f.CellIndex(i, j)] = 0;
      l_shape.heights[f.CellIndex(i, j)] = 0.0;
    }
  }
  set.patches.push_back(l_shape);
  // The same plane over a left-handed frame (v reversed, which Validate accepts): the normal
  // must still lie on the side n points to.
  hf::PatchFrame left = f;
  left.v = -f.v;
  set.patches.push_back(
      FullPatch(left, [&](double a, double b) { return slope_a * a - slope_b * b; }));
  ASSERT_TRUE(hf::ValidatePatchSet(set).ok());

  // In the frame the plane's normal is (-slope_a, -slope_b, 1); world = [u v n] times that.
  const Vec3 expected = (-slope_a * f.u - slope_b * f.v + f.n).normalized();
  const hf::PointList normals = Derive(set, {}, 1);
  ASSERT_EQ(normals.size(), 9u * 7u + (9u * 2u + 2u * 5u) + 9u * 7u);
  for (size_t p = 0; p < normals.size(); ++p) {
    EXPECT_NEAR((normals[p] - expected).norm(), 0.0, 1e-9) << "point " << p;
  }
}

TEST(DerivedNormals, PlaneInAQuantizedFrameIsPerpendicularToTheReconstructedGrid) {
  // Not quite orthogonal axes (as the coder may quantize them): the normal must still be that
  // of the reconstructed surface, perpendicular to the steps between neighbouring points.
  hf::PatchFrame f;
  f.origin = Vec3(0.3, -0.2, 1.0);
  f.u = Vec3(0.999, 0.031, -0.002);
  f.v = Vec3(-0.030, 0.998, 0.051);
  f.n = Vec3(0.004, -0.049, 1.001);
  f.cell_size = 0.013;
  f.width = 6;
  f.height = 5;
  hf::PatchSet set;
  set.patches.push_back(FullPatch(f, [](double a, double b) { return 2.5 * a - 0.8 * b; }));
  ASSERT_TRUE(hf::ValidatePatchSet(set).ok());
  const hf::PointList normals = Derive(set, {}, 1);
  const hf::Patch &patch = set.patches[0];
  const std::vector<std::pair<int, int>> cells = MaskedCells(patch);
  ASSERT_EQ(normals.size(), cells.size());
  auto point = [&](int i, int j) { return f.PointAt(i, j, patch.heights[f.CellIndex(i, j)]); };
  for (size_t p = 0; p < cells.size(); ++p) {
    const auto [i, j] = cells[p];
    const Vec3 step_u = (point(i == f.width - 1 ? i - 1 : i + 1, j) - point(i, j)).normalized();
    const Vec3 step_v = (point(i, j == f.height - 1 ? j - 1 : j + 1) - point(i, j)).normalized();
    EXPECT_NEAR(normals[p].norm(), 1.0, 1e-12);
    EXPECT_NEAR(normals[p].dot(step_u), 0.0, 1e-9) << "point " << p;
    EXPECT_NEAR(normals[p].dot(step_v), 0.0, 1e-9) << "point " << p;
    EXPECT_GT(normals[p].dot(f.n), 0.0) << "point " << p;  // on the side the heights grow to
  }
}

// A sphere cap of radius `radius` over a disc of radius 0.8 * radius, centred in the grid.
hf::Patch SphereCap(const hf::PatchFrame &f, double radius, Vec3 *sphere_centre) {
  const double ca = 0.5 * f.width * f.cell_size, cb = 0.5 * f.height * f.cell_size;
  hf::Patch patch;
  patch.frame = f;
  patch.mask.assign(f.cell_count(), 0);
  patch.heights.assign(f.cell_count(), 0.0);
  const double disc = 0.8 * radius;
  for (int j = 0; j < f.height; ++j) {
    for (int i = 0; i < f.width; ++i) {
      const double x = (i + 0.5) * f.cell_size - ca, y = (j + 0.5) * f.cell_size - cb;
      if (x * x + y * y >= disc * disc) continue;
      patch.mask[f.CellIndex(i, j)] = 1;
      patch.heights[f.CellIndex(i, j)] = std::sqrt(radius * radius - x * x - y * y) - radius;
    }
  }
  *sphere_centre = f.origin + ca * f.u + cb * f.v - radius * f.n;
  return patch;
}

TEST(DerivedNormals, SphereCapInteriorNormalsAreRadial) {
  const double radius = 1.5;
  const hf::PatchFrame f = RotatedFrame(120, 110, 0.025, -2.2, Vec3(0.3, 1.0, -0.4));
  Vec3 centre;
  hf::PatchSet set;
  set.patches.push_back(SphereCap(f, radius, &centre));
  ASSERT_TRUE(hf::ValidatePatchSet(set).ok());
  const hf::PointList points = hf::ReconstructPoints(set);
  const hf::PointList normals = Derive(set, {}, 2);
  ASSERT_EQ(normals.size(), points.size());
  const hf::Patch &patch = set.patches[0];
  const std::vector<std::pair<int, int>> cells = MaskedCells(patch);
  auto masked = [&](int i, int j) { return patch.mask[f.CellIndex(i, j)] != 0; };
  size_t interior = 0;
  double worst = 0.0;
  for (size_t p = 0; p < cells.size(); ++p) {
    const auto [i, j] = cells[p];
    EXPECT_NEAR(normals[p].norm(), 1.0, 1e-12);
    if (!masked(i - 1, j) || !masked(i + 1, j) || !masked(i, j - 1) || !masked(i, j + 1)) continue;
    ++interior;
    worst = std::max(worst, AngleDegrees(normals[p], points[p] - centre));
  }
  EXPECT_GT(interior, 5000u);
  // Slopes reach 4/3 at the rim; central differences err by ~cell^2 h''' / 6.
  EXPECT_LT(worst, 1.0);
}

TEST(DerivedNormals, IrregularMaskWithIsolatedCellsGivesFiniteUnitNormals) {
  const hf::PatchFrame f = RotatedFrame(40, 30, 0.1, 1.1, Vec3(0.0, 1.0, 1.0));
  hf::Patch patch;
  patch.frame = f;
  patch.mask.assign(f.cell_count(), 0);
  patch.heights.assign(f.cell_count(), 0.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (size_t c = 0; c < f.cell_count(); ++c) {
    patch.mask[c] = unit(rng) < 0.3;
    if (patch.mask[c]) patch.heights[c] = 3.0 * (unit(rng) - 0.5);
  }
  // One cell surely alone (its 8 neighbours cleared), at a steep height.
  for (int dj = -1; dj <= 1; ++dj) {
    for (int di = -1; di <= 1; ++di) {
      patch.mask[f.CellIndex(10 + di, 10 + dj)] = 0;
      patch.heights[f.CellIndex(10 + di, 10 + dj)] = 0.0;
    }
  }
  patch.mask[f.CellIndex(10, 10)] = 1;
  patch.heights[f.CellIndex(10, 10)] = 25.0;
  // And one in the grid corner.
  patch.mask[f.CellIndex(0, 0)] = 1;
  patch.mask[f.CellIndex(1, 0)] = patch.mask[f.CellIndex(0, 1)] = 0;
  patch.heights[f.CellIndex(1, 0)] = patch.heights[f.CellIndex(0, 1)] = 0.0;
  hf::PatchSet set;
  set.patches.push_back(patch);
  ASSERT_TRUE(hf::ValidatePatchSet(set).ok());

  const hf::PointList normals = Derive(set, {}, 1);
  const std::vector<std::pair<int, int>> cells = MaskedCells(patch);
  ASSERT_EQ(normals.size(), cells.size());
  size_t isolated_seen = 0;
  for (size_t p = 0; p < cells.size(); ++p) {
    ASSERT_TRUE(normals[p].allFinite()) << "point " << p;
    EXPECT_NEAR(normals[p].norm(), 1.0, 1e-12) << "point " << p;
    EXPECT_GT(normals[p].dot(f.n), 0.0) << "point " << p;
    const auto [i, j] = cells[p];
    if ((i == 10 && j == 10) || (i == 0 && j == 0)) {
      // No neighbour along either axis: flat, the frame's normal.
      EXPECT_NEAR((normals[p] - f.n).norm(), 0.0, 1e-12);
      ++isolated_seen;
    }
  }
  EXPECT_EQ(isolated_seen, 2u);
}

TEST(DerivedNormals, LayerPointsTakeThePlaneNormalWithThePatchSign) {
  // The frame's n points down (z < 0): a layer oriented towards +z would be the wrong way.
  const double slope_a = 0.2, slope_b = 0.45;
  const hf::PatchFrame f = RotatedFrame(20, 20, 0.05, 2.6, Vec3(1.0, 0.2, 0.1));
  ASSERT_LT(f.n.z(), 0.0);
  hf::PatchSet down;
  down.patches.push_back(
      FullPatch(f, [&](double a, double b) { return slope_a * a + slope_b * b; }));
  const Vec3 expected = (-slope_a * f.u - slope_b * f.v + f.n).normalized();
  ASSERT_LT(expected.z(), 0.0);
  // The very same grid points from the flipped frame (u and v swapped, n reversed): the same
  // neighbourhoods, so only the patch can tell the layer which way to face.
  hf::PatchFrame flipped = f;
  flipped.u = f.v;
  flipped.v = f.u;
  flipped.n = -f.n;
  hf::PatchSet up;
  up.patches.push_back(
      FullPatch(flipped, [&](double a, double b) { return -(slope_a * b + slope_b * a); }));
  // Layer points on the same plane just beyond the patch's far u edge, off the cell centres.
  hf::PointList layer;
  for (int k = 0; k < 12; ++k) {
    const double a = (20.0 + 0.3 + 0.4 * (k % 3)) * f.cell_size;
    const double b = (2.0 + 1.37 * k) * f.cell_size;
    layer.push_back(f.origin + a * f.u + b * f.v + (slope_a * a + slope_b * b) * f.n);
  }
  const size_t grid = down.MaskedCount();
  const hf::PointList normals_down = Derive(down, layer, 1);
  const hf::PointList normals_up = Derive(up, layer, 1);
  ASSERT_EQ(normals_down.size(), grid + layer.size());
  ASSERT_EQ(normals_up.size(), grid + layer.size());
  EXPECT_NEAR((normals_up[0] + expected).norm(), 0.0, 1e-9);  // the flipped patch faces up
  for (size_t k = 0; k < layer.size(); ++k) {
    EXPECT_NEAR((normals_down[grid + k] - expected).norm(), 0.0, 1e-9) << "layer point " << k;
    EXPECT_NEAR((normals_up[grid + k] + expected).norm(), 0.0, 1e-9) << "layer point " << k;
  }
}

TEST(DerivedNormals, LayerWithoutGridPointsUsesItselfAndFacesUp) {
  // A tilted planar layer whose downward normal must be turned to +z.
  const Vec3 down = Vec3(0.3, -0.4, -1.0).normalized();
  const Vec3 t1 = down.unitOrthogonal(), t2 = down.cross(t1);
  hf::PointList layer;
  for (int j = 0; j < 6; ++j) {
    for (int i = 0; i < 7; ++i) layer.push_back(Vec3(5, 1, -2) + 0.1 * i * t1 + 0.13 * j * t2);
  }
  const hf::PointList normals = Derive(hf::PatchSet(), layer, 1);
  ASSERT_EQ(normals.size(), layer.size());
  for (size_t k = 0; k < layer.size(); ++k) {
    EXPECT_NEAR((normals[k] + down).norm(), 0.0, 1e-9) << "layer point " << k;
  }
  // Too few points for a plane: (0, 0, 1).
  const hf::PointList two = Derive(hf::PatchSet(), {Vec3(1, 2, 3), Vec3(1, 2, 4)}, 1);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], Vec3(0, 0, 1));
  EXPECT_EQ(two[1], Vec3(0, 0, 1));
}

TEST(DerivedNormals, ResultDoesNotDependOnThreads) {
  // Enough rows (> 256) and layer points (> 1024) for the work to split over threads.
  hf::PatchSet set;
  Vec3 centre;
  set.patches.push_back(SphereCap(RotatedFrame(90, 200, 0.01, 0.4, Vec3(1, 1, 0)), 1.0, &centre));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  hf::Patch rough = FullPatch(RotatedFrame(30, 150, 0.02, -1.9, Vec3(0, 1, 0)),
                              [&](double, double) { return 0.05 * unit(rng); });
  for (uint8_t &m : rough.mask) m = unit(rng) < 0.6;
  for (size_t c = 0; c < rough.mask.size(); ++c) {
    if (!rough.mask[c]) rough.heights[c] = 0.0;
  }
  set.patches.push_back(rough);
  ASSERT_TRUE(hf::ValidatePatchSet(set).ok());
  hf::PointList layer;
  for (int k = 0; k < 3000; ++k) {
    layer.push_back(Vec3(unit(rng), unit(rng), unit(rng)) * 2.0 - Vec3(0, 1, -1));
  }
  const hf::PointList one = Derive(set, layer, 1);
  ASSERT_EQ(one.size(), set.MaskedCount() + layer.size());
  for (int threads : {2, 3, 0}) {
    const hf::PointList many = Derive(set, layer, threads);
    ASSERT_EQ(many.size(), one.size());
    size_t differing = 0;
    for (size_t p = 0; p < one.size(); ++p) differing += many[p] != one[p];
    EXPECT_EQ(differing, 0u) << threads << " threads";
  }
}

TEST(DerivedNormals, EmptyInputAndBadInput) {
  auto empty = hf::DeriveNormals(hf::PatchSet(), {}, 2);
  ASSERT_TRUE(empty.ok()) << empty.status().message();
  EXPECT_TRUE(empty.value().empty());

  hf::PatchSet good;
  good.patches.push_back(FullPatch(RotatedFrame(4, 4, 0.1, 0.0, Vec3::UnitZ()),
                                   [](double a, double) { return a; }));
  ASSERT_TRUE(hf::DeriveNormals(good, {Vec3(0, 0, 0)}, 1).ok());

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  hf::PatchSet bad_height = good;
  bad_height.patches[0].heights[5] = nan;
  auto status = hf::DeriveNormals(bad_height, {}, 1);
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.status().code(), hf::Status::kInvalidArgument);

  hf::PatchSet bad_frame = good;
  bad_frame.patches[0].frame.origin.x() = inf;
  EXPECT_FALSE(hf::DeriveNormals(bad_frame, {}, 1).ok());

  status = hf::DeriveNormals(good, {Vec3(0, 0, 0), Vec3(1, nan, 0)}, 1);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.status().message().find("layer point 1"), std::string::npos)
      << status.status().message();
  EXPECT_FALSE(hf::DeriveNormals(hf::PatchSet(), {Vec3(inf, 0, 0)}, 1).ok());

  // Finite heights whose difference overflows: reported, not turned into NaN normals.
  hf::PatchSet overflow = good;
  overflow.patches[0].heights[4] = -1.5e308;
  overflow.patches[0].heights[6] = 1.5e308;
  status = hf::DeriveNormals(overflow, {}, 1);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.status().message().find("overflow"), std::string::npos)
      << status.status().message();
}

}  // namespace
