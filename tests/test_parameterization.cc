#include <algorithm>
#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "hfcore/geometry/neighbours.h"
#include "hfcore/geometry/parameterization.h"
#include "hfcore/patch.h"
#include "util/surfaces.h"

namespace {

using hf::PointList;
using hf::Vec3;

std::vector<uint32_t> AllIndices(size_t n) {
  std::vector<uint32_t> all(n);
  std::iota(all.begin(), all.end(), 0u);
  return all;
}

// A tilted, rotated rectangle of a plane: 2.0 x 0.8, spacing 0.01.
PointList TiltedSheet(Vec3 *normal) {
  const auto plane = hftest::SamplePlane(1.0, 0.01, 0.0);
  const Eigen::Matrix3d rot =
      (Eigen::AngleAxisd(0.4, Vec3::UnitX()) * Eigen::AngleAxisd(0.7, Vec3::UnitZ())).matrix();
  PointList pts;
  for (const Vec3 &p : plane.points) pts.push_back(rot * Vec3(2.0 * p.x(), 0.8 * p.y(), 0.0));
  *normal = rot * Vec3::UnitZ();
  return pts;
}

TEST(Parameterization, FrameOfATiltedSheet) {
  Vec3 normal;
  const PointList pts = TiltedSheet(&normal);
  const auto cluster = AllIndices(pts.size());
  auto result = hf::ParameterizeCluster(pts, cluster, normal, {}, 0.01);
  ASSERT_TRUE(result.ok()) << result.status().message();
  const hf::PatchParameterization &p = result.value();
  const hf::PatchFrame &f = p.frame;
  EXPECT_TRUE(f.Validate().ok());
  // Orthonormal, right-handed, n = the axis.
  EXPECT_NEAR(f.u.norm(), 1.0, 1e-12);
  EXPECT_NEAR(f.v.norm(), 1.0, 1e-12);
  EXPECT_NEAR(f.u.dot(f.v), 0.0, 1e-12);
  EXPECT_LT((f.u.cross(f.v) - f.n).norm(), 1e-12);
  EXPECT_LT((f.n - normal).norm(), 1e-12);
  // u along the long side (2.0) of the sheet; the grid is wider than tall.
  EXPECT_GT(f.width, f.height);
  EXPECT_NEAR(f.width * f.cell_size, 2.0, 3 * f.cell_size);
  EXPECT_NEAR(f.height * f.cell_size, 0.8, 3 * f.cell_size);
  // The base plane passes through the centroid: all points at height ~0.
  for (const Vec3 &q : pts) EXPECT_NEAR(f.HeightOf(q), 0.0, 1e-9);
  // Density ~ spacing (jittered grid, 3 nearest neighbours: between 1 and 1.3 spacings).
  EXPECT_GT(p.density, 0.02 * 0.9 / 2);
  EXPECT_LT(p.density, 0.02 * 1.3);
  EXPECT_DOUBLE_EQ(p.support_radius, 1.5 * p.density);
  // Masked cells match the point count within 2 %.
  EXPECT_EQ(p.target_cells, pts.size());
  EXPECT_LE(std::abs(double(p.masked_cells) - double(pts.size())), 0.02 * pts.size());
  // masked_cells counts the trimmed support (an open sheet: its border trimmed), a subset of
  // the plain disc union.
  const hf::SupportTrim trim = hf::MakeSupportTrim({}, p.density, nullptr);
  const auto mask = hf::ComputeSupportMask(f, pts, cluster, p.support_radius, &trim);
  EXPECT_EQ(static_cast<size_t>(std::count(mask.begin(), mask.end(), 1)), p.masked_cells);
  const auto untrimmed = hf::ComputeSupportMask(f, pts, cluster, p.support_radius);
  for (size_t c = 0; c < mask.size(); ++c) EXPECT_LE(mask[c], untrimmed[c]);
  EXPECT_LT(std::count(mask.begin(), mask.end(), 1), std::count(untrimmed.begin(), untrimmed.end(), 1));
}

TEST(Parameterization, SamplingScaleUpAndDownSamples) {
  Vec3 normal;
  const PointList pts = TiltedSheet(&normal);
  const auto cluster = AllIndices(pts.size());
  for (double scale : {0.25, 2.0}) {
    hf::ParameterizationOptions options;
    options.sampling_scale = scale;
    auto result = hf::ParameterizeCluster(pts, cluster, normal, options, 0.01);
    ASSERT_TRUE(result.ok());
    const double target = scale * pts.size();
    EXPECT_LE(std::abs(result.value().masked_cells - target), 0.02 * target) << scale;
  }
}

TEST(Parameterization, SupportMaskMatchesBruteForce) {
  // An L-shaped cluster on a curved surface, and a frame perturbed as quantization would.
  const auto terrain = hftest::SampleTerrain(1.0, 0.02, 0.1, 4.0);
  std::vector<uint32_t> cluster;
  for (uint32_t i = 0; i < terrain.points.size(); ++i) {
    const Vec3 &p = terrain.points[i];
    if (p.x() < 0.4 || p.y() < 0.3) cluster.push_back(i);
  }
  auto result = hf::ParameterizeCluster(terrain.points, cluster, Vec3(0.05, 0, 1), {}, 0.02);
  ASSERT_TRUE(result.ok());
  hf::PatchFrame f = result.value().frame;
  f.origin += Vec3(1e-4, -2e-4, 3e-5);
  f.u = (f.u + Vec3(1e-5, 0, 0)).normalized();
  f.cell_size *= 1.001;
  const double radius = result.value().support_radius;
  const auto mask = hf::ComputeSupportMask(f, terrain.points, cluster, radius);
  ASSERT_EQ(mask.size(), f.cell_count());
  size_t masked = 0;
  for (int j = 0; j < f.height; ++j) {
    for (int i = 0; i < f.width; ++i) {
      // Projection along n (what the resampling line uses), in world units.
      double best = 1e300;
      for (uint32_t k : cluster) {
        const hf::Vec2 g = f.GridCoordinates(terrain.points[k]) - hf::Vec2(i + 0.5, j + 0.5);
        best = std::min(best, g.squaredNorm() * f.cell_size * f.cell_size);
      }
      const bool inside = std::sqrt(best) < radius;
      // Cells right at the radius may go either way by rounding.
      if (std::abs(std::sqrt(best) - radius) > 1e-9) {
        EXPECT_EQ(mask[f.CellIndex(i, j)], inside ? 1 : 0) << i << "," << j;
      }
      masked += mask[f.CellIndex(i, j)];
    }
  }
  // The perturbed frame still has about as many cells as points.
  EXPECT_LE(std::abs(double(masked) - double(cluster.size())), 0.05 * cluster.size());
}

TEST(Parameterization, DegenerateClusters) {
  // One point: a 1x1 grid with its one cell masked, using the fallback density.
  const PointList one = {Vec3(1, 2, 3)};
  auto r = hf::ParameterizeCluster(one, {0}, Vec3::UnitZ(), {}, 0.05);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r.value().density, 0.05);
  EXPECT_EQ(r.value().masked_cells, 1u);
  EXPECT_TRUE(r.value().frame.Validate().ok());
  // Points on a line along the axis all project to one spot.
  const PointList column = {Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0, 0, 2), Vec3(0, 0, 3)};
  r = hf::ParameterizeCluster(column, AllIndices(4), Vec3::UnitZ(), {}, 0.05);
  ASSERT_TRUE(r.ok());
  EXPECT_GE(r.value().masked_cells, 1u);
  // Collinear projections: a strip one cell high.
  PointList strip;
  for (int i = 0; i < 50; ++i) strip.push_back(Vec3(0.01 * i, 0, 0));
  r = hf::ParameterizeCluster(strip, AllIndices(50), Vec3::UnitZ(), {}, 0.05);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.value().frame.Validate().ok());
  EXPECT_LE(std::abs(double(r.value().masked_cells) - 50.0), 2.0);
}

TEST(Parameterization, BadArgumentsAreErrors) {
  const PointList pts = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  EXPECT_FALSE(hf::ParameterizeCluster(pts, {}, Vec3::UnitZ(), {}, 0.1).ok());
  EXPECT_FALSE(hf::ParameterizeCluster(pts, {0, 1, 2}, Vec3::Zero(), {}, 0.1).ok());
  EXPECT_FALSE(hf::ParameterizeCluster(pts, {0, 7}, Vec3::UnitZ(), {}, 0.1).ok());
  EXPECT_FALSE(hf::ParameterizeCluster(pts, {0, 1, 2}, Vec3::UnitZ(), {}, 0.0).ok());
  hf::ParameterizationOptions bad;
  bad.sampling_scale = 0.0;
  const auto r = hf::ParameterizeCluster(pts, {0, 1, 2}, Vec3::UnitZ(), bad, 0.1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("scale"), std::string::npos);
}

}  // namespace

namespace {

// A unit square on a jittered grid of `spacing` with a round hole (centre (0.5, 0.5), radius
// 0.15) and a wavy top border y = 0.9 + 0.04 sin(10 x).
double WavyTop(double x) { return 0.9 + 0.04 * std::sin(10.0 * x); }
bool InSquareWithHole(const Vec3 &p) {
  return (p.head<2>() - hf::Vec2(0.5, 0.5)).norm() >= 0.15 && p.y() <= WavyTop(p.x());
}

}  // namespace

TEST(Parameterization, TrimmedSupportStopsAtHolesAndBorders) {
  const auto plane = hftest::SamplePlane(1.0, 0.01, 0.0);
  PointList pts;
  for (const Vec3 &p : plane.points)
    if (InSquareWithHole(p)) pts.push_back(p);
  const auto cluster = AllIndices(pts.size());
  auto result = hf::ParameterizeCluster(pts, cluster, Vec3::UnitZ(), {}, 0.01);
  ASSERT_TRUE(result.ok());
  const hf::PatchParameterization &p = result.value();
  const hf::PatchFrame &f = p.frame;
  const hf::SupportTrim trim = hf::MakeSupportTrim({}, p.density, nullptr);
  const auto mask = hf::ComputeSupportMask(f, pts, cluster, p.support_radius, &trim);
  const auto untrimmed = hf::ComputeSupportMask(f, pts, cluster, p.support_radius);
  const double half = 0.5 * p.density;
  size_t beyond_untrimmed = 0;
  for (int j = 0; j < f.height; ++j) {
    for (int i = 0; i < f.width; ++i) {
      const Vec3 c = f.CellCentre(i, j);
      // How far the centre lies outside the sampled region (0 inside).
      double outside = std::max({0.0, 0.15 - (c.head<2>() - hf::Vec2(0.5, 0.5)).norm(),
                                 -c.x(), c.x() - 1.0, -c.y()});
      if (c.y() > WavyTop(c.x())) {
        double d = 1e9;
        for (int k = 0; k <= 4000; ++k) {
          const double x = k / 4000.0;
          d = std::min(d, std::hypot(c.x() - x, c.y() - WavyTop(x)));
        }
        outside = std::max(outside, d);
      }
      const size_t cell = f.CellIndex(i, j);
      if (outside > half) {
        EXPECT_EQ(mask[cell], 0) << "cell " << i << "," << j << " is " << outside / p.density
                                 << " spacings beyond the border";
        beyond_untrimmed += untrimmed[cell];
      }
      // Inside, at least one spacing from any border: nothing trimmed.
      if (outside == 0.0 && untrimmed[cell]) {
        const double to_hole = (c.head<2>() - hf::Vec2(0.5, 0.5)).norm() - 0.15;
        const double inner = std::min({to_hole, c.x(), 1.0 - c.x(), c.y(), WavyTop(c.x()) - c.y()});
        if (inner > 2.0 * p.density) {
          EXPECT_EQ(mask[cell], 1) << i << "," << j;
        }
      }
    }
  }
  // The untrimmed support does reach past the border (so the test above means something).
  EXPECT_GT(beyond_untrimmed, 50u);
}

TEST(Parameterization, TrimmedSupportStopsAtASeam) {
  // Two clusters of one plane meeting at x = 0.5: each one's support ends there (up to the
  // ownership margin and a cell), and together they leave no gap.
  const auto plane = hftest::SamplePlane(1.0, 0.01, 0.0);
  std::vector<uint32_t> left, right;
  for (uint32_t i = 0; i < plane.points.size(); ++i)
    (plane.points[i].x() < 0.5 ? left : right).push_back(i);
  auto result = hf::ParameterizeCluster(plane.points, left, Vec3::UnitZ(), {}, 0.01, &right);
  ASSERT_TRUE(result.ok());
  const hf::PatchParameterization &p = result.value();
  const hf::PatchFrame &f = p.frame;
  const hf::SupportTrim trim = hf::MakeSupportTrim({}, p.density, &right);
  const auto mask = hf::ComputeSupportMask(f, plane.points, left, p.support_radius, &trim);
  double max_x = -1e9;
  for (int j = 0; j < f.height; ++j)
    for (int i = 0; i < f.width; ++i)
      if (mask[f.CellIndex(i, j)]) max_x = std::max(max_x, f.CellCentre(i, j).x());
  EXPECT_LT(max_x, 0.5 + 0.25 * p.density + f.cell_size);
  EXPECT_GT(max_x, 0.5 - f.cell_size);
  // Without the neighbour the same cluster's border is an open border: also trimmed, but it is
  // the seam rule that stops the support within a cell of x = 0.5 here.
  EXPECT_NEAR(p.masked_cells, left.size(), 0.02 * left.size());
}
