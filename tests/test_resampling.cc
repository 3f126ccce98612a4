// Resampling and the whole geometry pipeline (BuildHeightFields) on generated surfaces.
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include <gtest/gtest.h>

#include "hfcore/geometry/height_field_builder.h"
#include "hfcore/geometry/mls.h"
#include "hfcore/geometry/neighbours.h"
#include "hfcore/geometry/resampling.h"
#include "hfcore/mesh_distance.h"
#include "hfcore/patch.h"
#include "util/surfaces.h"

namespace {

using hf::PointList;
using hf::Vec3;

constexpr double kPi = 3.14159265358979323846;

hf::HeightFieldResult BuildOrFail(const PointList &points, const PointList *normals,
                                  hf::HeightFieldOptions options = {}) {
  if (options.threads == 0) options.threads = 2;
  auto result = hf::BuildHeightFields(points, normals, options);
  EXPECT_TRUE(result.ok()) << result.status().message();
  return result.ok() ? std::move(result).value() : hf::HeightFieldResult();
}

// The properties every patch set of a sampled surface must have.
void CheckHeightFields(const PointList &input, const hf::HeightFieldResult &result,
                       const hf::HeightFieldOptions &options) {
  const hf::PatchSet &set = result.patches;
  ASSERT_TRUE(hf::ValidatePatchSet(set).ok());
  ASSERT_FALSE(set.patches.empty());
  const double diagonal = hf::ComputeBoundingBox(input).diagonal();
  std::vector<uint32_t> patch_of;
  const PointList resampled = hf::ReconstructPoints(set, &patch_of);

  // About as many points as the input.
  EXPECT_NEAR(double(resampled.size()), double(input.size()), 0.05 * input.size());
  EXPECT_EQ(resampled.size(), result.report.resampled_points);

  // On the MLS surface of the input (the same surface the builder used).
  const hf::MlsSurface surface(input, options.mls);
  double worst = 0.0;
  for (const Vec3 &p : resampled) {
    const hf::MlsProjection proj = surface.Project(p);
    ASSERT_TRUE(proj.ok);
    worst = std::max(worst, (proj.point - p).norm());
  }
  EXPECT_LE(worst, 1e-5 * diagonal);

  // True height fields: one point per cell, inside its own cell's column, finite heights, and
  // no folds: between 4-neighbour cells the height changes by less than the cell size times
  // the tangent of the widest admissible slope (the merge cone, plus 10 degrees for the
  // difference between PCA normals and the MLS surface).
  const double max_angle =
      std::min(89.0, std::max(options.partition.max_merge_angle_degrees,
                              result.report.partition.final_merge_angle_degrees) +
                         10.0);
  const double max_slope = std::tan(max_angle * kPi / 180.0);
  size_t k = 0;
  for (const hf::Patch &patch : set.patches) {
    const hf::PatchFrame &f = patch.frame;
    for (int j = 0; j < f.height; ++j) {
      for (int i = 0; i < f.width; ++i) {
        const size_t c = f.CellIndex(i, j);
        if (!patch.mask[c]) continue;
        ASSERT_TRUE(std::isfinite(patch.heights[c]));
        const hf::Vec2 g = f.GridCoordinates(resampled[k++]);
        EXPECT_NEAR(g.x(), i + 0.5, 1e-6);
        EXPECT_NEAR(g.y(), j + 0.5, 1e-6);
        if (i + 1 < f.width && patch.mask[c + 1]) {
          EXPECT_LE(std::abs(patch.heights[c + 1] - patch.heights[c]), max_slope * f.cell_size);
        }
        if (j + 1 < f.height && patch.mask[c + f.width]) {
          EXPECT_LE(std::abs(patch.heights[c + f.width] - patch.heights[c]),
                    max_slope * f.cell_size);
        }
      }
    }
  }
  // No holes: every input point has a resampled point nearby (a few cell sizes).
  double max_cell = 0.0;
  for (const hf::Patch &patch : set.patches) max_cell = std::max(max_cell, patch.frame.cell_size);
  const hf::KdTree3 tree(resampled);
  double farthest = 0.0;
  for (const Vec3 &p : input) farthest = std::max(farthest, tree.Nearest(p).sq_dist);
  EXPECT_LT(std::sqrt(farthest), 3.0 * max_cell);
}

TEST(HeightFields, SphereWithEstimatedNormals) {
  const auto s = hftest::SampleSphere(1.0, 0.03);
  const hf::HeightFieldOptions options;
  const hf::HeightFieldResult r = BuildOrFail(s.points, nullptr, options);
  CheckHeightFields(s.points, r, options);
  EXPECT_TRUE(r.report.normals_estimated);
  EXPECT_LE(r.report.patch_count, 10u);
  EXPECT_EQ(r.report.stages.size(), 8u);
}

TEST(HeightFields, TorusWithGivenNormals) {
  const auto s = hftest::SampleTorus(1.0, 0.35, 0.025);
  const hf::HeightFieldOptions options;
  const hf::HeightFieldResult r = BuildOrFail(s.points, &s.normals, options);
  CheckHeightFields(s.points, r, options);
  EXPECT_FALSE(r.report.normals_estimated);
}

TEST(HeightFields, NoisyPlaneAndTerrainAreOnePatch) {
  const auto plane = hftest::SamplePlane(1.0, 0.01, 0.001);
  const hf::HeightFieldOptions options;
  hf::HeightFieldResult r = BuildOrFail(plane.points, nullptr, options);
  CheckHeightFields(plane.points, r, options);
  EXPECT_EQ(r.report.patch_count, 1u);
  const auto terrain = hftest::SampleTerrain(2.0, 0.02, 0.15, 3.0);
  r = BuildOrFail(terrain.points, nullptr, options);
  CheckHeightFields(terrain.points, r, options);
  EXPECT_EQ(r.report.patch_count, 1u);
}

// The outer surface of two boxes standing side by side, the second lower: faces meet at convex
// edges and, where the lower box touches the wall of the higher one, at a concave edge.
hftest::SampledSurface TouchingBoxes() {
  const auto a = hftest::SampleBox(Vec3(0, 0, 0), Vec3(1, 0.7, 0.5), 0.02, 3);
  const auto b = hftest::SampleBox(Vec3(1, 0, 0), Vec3(1.6, 0.7, 0.3), 0.02, 4);
  hftest::SampledSurface s;
  for (size_t i = 0; i < a.points.size(); ++i) {
    const Vec3 &p = a.points[i];
    if (p.x() == 1.0 && p.z() < 0.3) continue;  // covered by the lower box
    s.points.push_back(p);
    s.normals.push_back(a.normals[i]);
  }
  for (size_t i = 0; i < b.points.size(); ++i) {
    if (b.points[i].x() == 1.0) continue;  // against the higher box
    s.points.push_back(b.points[i]);
    s.normals.push_back(b.normals[i]);
  }
  return s;
}

TEST(HeightFields, BoxAndTouchingBoxes) {
  const auto box = hftest::SampleBox(Vec3(0, 0, 0), Vec3(1, 0.7, 0.5), 0.02, 3);
  const hf::HeightFieldOptions options;
  hf::HeightFieldResult r = BuildOrFail(box.points, &box.normals, options);
  CheckHeightFields(box.points, r, options);
  const auto boxes = TouchingBoxes();
  r = BuildOrFail(boxes.points, &boxes.normals, options);
  CheckHeightFields(boxes.points, r, options);
  r = BuildOrFail(boxes.points, nullptr, options);  // estimated normals, creases and all
  CheckHeightFields(boxes.points, r, options);
}

TEST(HeightFields, CoincidentOpposedWallsStayHeightFields) {
  // Two closed boxes sharing the face x = 1: there two sheets with opposite normals lie on top
  // of each other (a non-manifold input). Patches must still be height fields without jumps;
  // cells the MLS surface cannot resolve near the junctions may be dropped.
  auto a = hftest::SampleBox(Vec3(0, 0, 0), Vec3(1, 0.7, 0.5), 0.02, 3);
  const auto b = hftest::SampleBox(Vec3(1, 0, 0), Vec3(1.6, 0.7, 0.5), 0.02, 4);
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  const hf::HeightFieldOptions options;
  const hf::HeightFieldResult r = BuildOrFail(a.points, &a.normals, options);
  ASSERT_TRUE(hf::ValidatePatchSet(r.patches).ok());
  EXPECT_GT(r.report.resampled_points, 0.85 * a.points.size());
  const double max_slope = std::tan(89.0 * kPi / 180.0);
  for (const hf::Patch &patch : r.patches.patches) {
    const hf::PatchFrame &f = patch.frame;
    for (int j = 0; j < f.height; ++j) {
      for (int i = 0; i + 1 < f.width; ++i) {
        const size_t c = f.CellIndex(i, j);
        if (patch.mask[c] && patch.mask[c + 1]) {
          EXPECT_LE(std::abs(patch.heights[c + 1] - patch.heights[c]), max_slope * f.cell_size);
        }
      }
    }
  }
}

TEST(HeightFields, SameResultForOneAndTwoThreads) {
  const auto s = hftest::SampleTorus(1.0, 0.4, 0.04);
  hf::HeightFieldOptions options;
  options.threads = 1;
  const hf::HeightFieldResult one = BuildOrFail(s.points, nullptr, options);
  options.threads = 2;
  const hf::HeightFieldResult two = BuildOrFail(s.points, nullptr, options);
  ASSERT_EQ(one.patches.patches.size(), two.patches.patches.size());
  for (size_t k = 0; k < one.patches.patches.size(); ++k) {
    const hf::Patch &a = one.patches.patches[k], &b = two.patches.patches[k];
    EXPECT_EQ(a.frame.origin, b.frame.origin);
    EXPECT_EQ(a.frame.u, b.frame.u);
    EXPECT_EQ(a.frame.n, b.frame.n);
    EXPECT_EQ(a.frame.cell_size, b.frame.cell_size);
    EXPECT_EQ(a.mask, b.mask);
    EXPECT_EQ(a.heights, b.heights);  // bit for bit
  }
  EXPECT_EQ(hf::ReconstructPoints(one.patches), hf::ReconstructPoints(two.patches));
}

TEST(HeightFields, SharedSurfaceAnalysisGivesTheSameResult) {
  // The grid-density search builds at several sampling scales on one analysis (MLS surface,
  // graph, oriented normals): each build must equal the one that computes its own.
  const auto s = hftest::SampleTorus(1.0, 0.4, 0.04);
  hf::HeightFieldOptions options;
  options.threads = 2;
  auto analysis = hf::AnalyzeSurface(s.points, nullptr, options);
  ASSERT_TRUE(analysis.ok()) << analysis.status().message();
  ASSERT_EQ(analysis.value()->stages.size(), 4u);  // mls, neighbours, normals, orientation
  for (double scale : {1.0, 0.5}) {
    hf::HeightFieldOptions own = options;
    own.parameterization.sampling_scale = scale;
    hf::HeightFieldOptions shared = own;
    shared.analysis = analysis.value().get();
    int stages_called = 0;
    shared.on_stage = [&](const hf::StageTiming &) { ++stages_called; };
    const hf::HeightFieldResult a = BuildOrFail(s.points, nullptr, own);
    const hf::HeightFieldResult b = BuildOrFail(s.points, nullptr, shared);
    // The shared stages are reported (their time, once) but not run again.
    EXPECT_EQ(b.report.stages.size(), a.report.stages.size());
    EXPECT_EQ(stages_called, static_cast<int>(a.report.stages.size()) - 4);
    EXPECT_EQ(a.report.normals_estimated, b.report.normals_estimated);
    ASSERT_EQ(a.patches.patches.size(), b.patches.patches.size()) << "scale " << scale;
    for (size_t k = 0; k < a.patches.patches.size(); ++k) {
      EXPECT_EQ(a.patches.patches[k].mask, b.patches.patches[k].mask);
      EXPECT_EQ(a.patches.patches[k].heights, b.patches.patches[k].heights);  // bit for bit
    }
  }
  // An analysis of other points, or made for given normals, is refused.
  const PointList other = s.points;
  hf::HeightFieldOptions wrong = options;
  wrong.analysis = analysis.value().get();
  const auto mismatched = hf::BuildHeightFields(other, nullptr, wrong);
  ASSERT_FALSE(mismatched.ok());
  EXPECT_NE(mismatched.status().message().find("surface analysis"), std::string::npos);
  const auto with_normals = hf::BuildHeightFields(s.points, &s.normals, wrong);
  EXPECT_FALSE(with_normals.ok());
  // AnalyzeSurface checks its input like BuildHeightFields.
  EXPECT_FALSE(hf::AnalyzeSurface(PointList(), nullptr, options).ok());
}

// Without the support trim the grids read only the partition's first neighbours of each
// point: an analysis cut to those (KeepForGrids) builds the same patches; with the trim, which
// walks whole lists, the cut analysis is refused, and KeepForGrids leaves it whole.
TEST(HeightFields, AnalysisKeptForGridsGivesTheSameResult) {
  const auto s = hftest::SampleTorus(1.0, 0.4, 0.04);
  hf::HeightFieldOptions options;
  options.threads = 2;
  options.parameterization.trim_support = false;
  auto analysis = hf::AnalyzeSurface(s.points, nullptr, options);
  ASSERT_TRUE(analysis.ok()) << analysis.status().message();
  const hf::KnnGraph whole = analysis.value()->graph;
  hf::KeepForGrids(options, analysis.value().get());
  const hf::KnnGraph &cut = analysis.value()->graph;
  const int kept = options.partition.boundary_neighbours;
  ASSERT_LT(kept, whole.k);
  EXPECT_EQ(cut.k, whole.k);
  ASSERT_EQ(cut.neighbours.size(), s.points.size() * kept);
  for (size_t i = 0; i < s.points.size(); i += 97) {
    ASSERT_EQ(cut.end(i) - cut.begin(i), uint32_t(kept));
    for (int e = 0; e < kept; ++e)
      ASSERT_EQ(cut.neighbours[cut.begin(i) + e], whole.neighbours[whole.begin(i) + e]);
  }
  hf::HeightFieldOptions shared = options;
  shared.analysis = analysis.value().get();
  const hf::HeightFieldResult a = BuildOrFail(s.points, nullptr, options);
  const hf::HeightFieldResult b = BuildOrFail(s.points, nullptr, shared);
  ASSERT_EQ(a.patches.patches.size(), b.patches.patches.size());
  for (size_t k = 0; k < a.patches.patches.size(); ++k) {
    EXPECT_EQ(a.patches.patches[k].mask, b.patches.patches[k].mask);
    EXPECT_EQ(a.patches.patches[k].heights, b.patches.patches[k].heights);  // bit for bit
  }
  shared.parameterization.trim_support = true;
  const auto refused = hf::BuildHeightFields(s.points, nullptr, shared);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("cut for options without the support trim"),
            std::string::npos)
      << refused.status().message();
  hf::HeightFieldOptions trimmed = options;
  trimmed.parameterization.trim_support = true;
  auto whole_analysis = hf::AnalyzeSurface(s.points, nullptr, trimmed);
  ASSERT_TRUE(whole_analysis.ok());
  hf::KeepForGrids(trimmed, whole_analysis.value().get());
  EXPECT_EQ(whole_analysis.value()->graph.neighbours, whole.neighbours);
}

TEST(HeightFields, AdjustedFramesAreResampledAsGiven) {
  // The coder quantizes frames: emulate it by rounding origin, axes and cell size.
  const auto s = hftest::SampleSphere(1.0, 0.04);
  hf::HeightFieldOptions options;
  size_t calls = 0;
  std::vector<hf::PatchFrame> given;
  options.adjust_frame = [&](size_t patch, const hf::PatchFrame &frame) {
    EXPECT_EQ(patch, calls++);
    hf::PatchFrame q = frame;
    auto round = [](double x, double step) { return std::round(x / step) * step; };
    for (int c = 0; c < 3; ++c) {
      q.origin[c] = round(q.origin[c], 1e-3);
      q.u[c] = round(q.u[c], 1e-3);
      q.v[c] = round(q.v[c], 1e-3);
      q.n[c] = round(q.n[c], 1e-3);
    }
    q.cell_size = round(q.cell_size, 1e-4);
    given.push_back(q);
    return q;
  };
  const hf::HeightFieldResult r = BuildOrFail(s.points, nullptr, options);
  EXPECT_GT(calls, 0u);
  CheckHeightFields(s.points, r, options);
  for (const hf::Patch &patch : r.patches.patches) {
    ASSERT_LT(patch.cluster_index, given.size());
    const hf::PatchFrame &g = given[patch.cluster_index];
    EXPECT_TRUE(g.origin == patch.frame.origin && g.u == patch.frame.u && g.v == patch.frame.v &&
                g.n == patch.frame.n && g.cell_size == patch.frame.cell_size);
  }
  // An invalid adjusted frame is reported, not resampled.
  options.adjust_frame = [](size_t, const hf::PatchFrame &frame) {
    hf::PatchFrame bad = frame;
    bad.cell_size = -1.0;
    return bad;
  };
  const auto bad = hf::BuildHeightFields(s.points, nullptr, options);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("adjusted frame"), std::string::npos);
}

TEST(HeightFields, StageCallbackAndReport) {
  const auto s = hftest::SampleSphere(1.0, 0.06);
  hf::HeightFieldOptions options;
  std::vector<std::string> stages;
  options.on_stage = [&](const hf::StageTiming &t) {
    stages.push_back(t.stage);
    EXPECT_GE(t.seconds, 0.0);
  };
  const hf::HeightFieldResult r = BuildOrFail(s.points, nullptr, options);
  EXPECT_EQ(stages, (std::vector<std::string>{"mls", "neighbours", "normals", "orientation",
                                              "partition", "parameterization", "resampling",
                                              "gap filling"}));
  const hf::HeightFieldReport &rep = r.report;
  EXPECT_EQ(rep.input_points, s.points.size());
  EXPECT_EQ(rep.patches.size(), rep.patch_count);
  size_t sum = 0, sources = 0;
  for (const hf::PatchReport &p : rep.patches) {
    sum += p.resampled;
    sources += p.source_points;
    EXPECT_EQ(p.support_cells, p.resampled + p.dropped);
  }
  EXPECT_EQ(sum, rep.resampled_points);
  EXPECT_EQ(sources + 0, s.points.size());  // no cluster was emptied on a clean sphere
  EXPECT_EQ(rep.support_cells, rep.resampled_points + rep.resampling.dropped());
  EXPECT_NE(hf::FormatReport(rep).find("resampling"), std::string::npos);
}

TEST(HeightFields, DegenerateInputs) {
  auto expect_error = [](const PointList &pts, const std::string &needle,
                         const PointList *normals = nullptr) {
    const auto r = hf::BuildHeightFields(pts, normals, {});
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find(needle), std::string::npos) << r.status().message();
  };
  expect_error({}, "no input points");
  expect_error({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}, "at least");
  expect_error(PointList(100, Vec3(1, 1, 1)), "same position");
  PointList line;
  for (int i = 0; i < 100; ++i) line.push_back(Vec3(i, 2 * i, 3 * i) * 0.01);
  expect_error(line, "collinear");
  PointList with_nan = hftest::SampleSphere(1.0, 0.2).points;
  with_nan[5].y() = std::nan("");
  expect_error(with_nan, "non-finite");
  const auto sphere = hftest::SampleSphere(1.0, 0.1);
  PointList short_normals(sphere.normals.begin(), sphere.normals.end() - 1);
  expect_error(sphere.points, "normals for", &short_normals);
  PointList zero_normals = sphere.normals;
  zero_normals[0] = Vec3::Zero();
  expect_error(sphere.points, "zero", &zero_normals);

  // Duplicated points are legal input: a valid result.
  auto dup = hftest::SampleSphere(1.0, 0.05);
  const size_t n = dup.points.size();
  for (size_t i = 0; i < n; i += 4) dup.points.push_back(dup.points[i]);
  const hf::HeightFieldOptions options;
  const hf::HeightFieldResult r = BuildOrFail(dup.points, nullptr, options);
  EXPECT_GT(r.report.resampled_points, 0u);
  ASSERT_TRUE(hf::ValidatePatchSet(r.patches).ok());
  // A handful of points of a plane (just enough for a fit) also gives a valid result.
  PointList few;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) few.push_back(Vec3(0.1 * i, 0.1 * j, 0.0));
  const auto small = hf::BuildHeightFields(few, nullptr, options);
  if (small.ok()) {
    EXPECT_TRUE(hf::ValidatePatchSet(small.value().patches).ok());
  } else {
    EXPECT_FALSE(small.status().message().empty());
  }
}

// A plane scanned in rows (5x denser along them than across): the border trim, whose
// neighbourhood is a few nearest-neighbour spacings, sees gaps between the rows everywhere,
// not a border; it would take most of the support, so it is abandoned, and the support
// covers the square. A plane sampled evenly keeps its trim (nothing to take but the rim).
TEST(HeightFields, BorderTrimIsAbandonedWhereItFollowsScanRows) {
  PointList rows;
  const double along = 0.01, across = 0.05;
  for (int j = 0; j * across <= 1.0; ++j)
    for (int i = 0; i * along <= 1.0; ++i) rows.push_back(Vec3(along * i, across * j, 0.0));
  hf::HeightFieldOptions options;
  options.threads = 2;
  ASSERT_TRUE(options.parameterization.trim_support);
  const hf::HeightFieldResult kept = BuildOrFail(rows, nullptr, options);
  EXPECT_TRUE(kept.report.trim_abandoned);
  options.max_trimmed_fraction = 1.0;  // never abandon
  const hf::HeightFieldResult forced = BuildOrFail(rows, nullptr, options);
  options.parameterization.trim_support = false;
  const hf::HeightFieldResult none = BuildOrFail(rows, nullptr, options);
  options.parameterization.trim_support = true;
  EXPECT_EQ(kept.report.support_cells, none.report.support_cells);  // abandoned = untrimmed
  EXPECT_FALSE(forced.report.trim_abandoned);
  EXPECT_GT(kept.report.support_cells, forced.report.support_cells);
  EXPECT_NE(hf::FormatReport(kept.report).find("border trim abandoned"), std::string::npos);

  const auto even = hftest::SamplePlane(1.0, 0.02, 0.0);
  options.max_trimmed_fraction = 0.3;
  EXPECT_FALSE(BuildOrFail(even.points, &even.normals, options).report.trim_abandoned);
}

TEST(Resampling, DropsCellsOutsideTheSurface) {
  // A plane cluster, but a grid twice as large as the sampled square: the cells beyond the
  // square must be dropped as "outside", never given a height.
  const auto plane = hftest::SamplePlane(1.0, 0.02, 0.0);
  std::vector<uint32_t> cluster(plane.points.size());
  for (uint32_t i = 0; i < cluster.size(); ++i) cluster[i] = i;
  const hf::MlsSurface surface(plane.points);
  hf::PatchFrame f;
  f.origin = Vec3(-0.5, -0.5, 0.0);
  f.cell_size = 0.04;
  f.width = f.height = 50;
  const std::vector<uint8_t> all(f.cell_count(), 1);
  auto resampled = hf::ResamplePatch(f, all, surface, plane.points, plane.normals, cluster, 0.02,
                                     std::sqrt(2.0), {}, 2);
  ASSERT_TRUE(resampled.ok()) << resampled.status().message();
  const hf::ResampledGrid &grid = resampled.value();
  EXPECT_EQ(grid.counts.resampled + grid.counts.dropped(), f.cell_count());
  EXPECT_GT(grid.counts.dropped(), f.cell_count() / 2);
  for (int j = 0; j < f.height; ++j) {
    for (int i = 0; i < f.width; ++i) {
      const Vec3 c = f.CellCentre(i, j);
      const bool well_inside = c.x() > 0.05 && c.x() < 0.95 && c.y() > 0.05 && c.y() < 0.95;
      const bool far_outside = c.x() < -0.1 || c.y() < -0.1 || c.x() > 1.1 || c.y() > 1.1;
      if (well_inside) {
        EXPECT_EQ(grid.mask[f.CellIndex(i, j)], 1) << i << "," << j;
      }
      if (far_outside) {
        EXPECT_EQ(grid.mask[f.CellIndex(i, j)], 0) << i << "," << j;
      }
      if (grid.mask[f.CellIndex(i, j)]) {
        EXPECT_NEAR(grid.heights[f.CellIndex(i, j)], 0.0, 1e-9);
      } else {
        EXPECT_EQ(grid.heights[f.CellIndex(i, j)], 0.0);
      }
    }
  }
}

// An n x n grid mesh, vertices `spacing` apart at heights height(i, j), with what
// ResamplePatch needs around it: the mesh's distance, the vertices as one cluster with up
// normals, and their MLS surface. Not copyable: the surface refers to the vertices.
struct GridMeshScene {
  GridMeshScene(int n, double spacing, const std::function<double(int, int)> &height)
      : mesh(hftest::GridMesh(n, spacing, height)),
        distance(hf::TriangleMeshDistance::Build(mesh)),
        normals(mesh.vertices.size(), Vec3(0, 0, 1)),
        cluster(mesh.vertices.size()),
        surface(mesh.vertices),
        spacing(spacing),
        diagonal(hf::ComputeBoundingBox(mesh.vertices).diagonal()) {
    for (uint32_t i = 0; i < cluster.size(); ++i) cluster[i] = i;
  }
  GridMeshScene(const GridMeshScene &) = delete;

  // Every cell of `frame`, on the MLS surface alone or against the mesh, on 2 threads.
  hf::StatusOr<hf::ResampledGrid> Resample(const hf::PatchFrame &frame, bool against_mesh,
                                           const hf::ResamplingOptions &options = {}) const {
    const std::vector<uint8_t> all(frame.cell_count(), 1);
    return hf::ResamplePatch(frame, all, surface, mesh.vertices, normals, cluster, spacing,
                             diagonal, options, 2, against_mesh ? &distance.value() : nullptr);
  }

  const hf::TriangleMesh mesh;
  const hf::StatusOr<hf::TriangleMeshDistance> distance;
  const PointList normals;
  std::vector<uint32_t> cluster;
  const hf::MlsSurface surface;
  const double spacing, diagonal;
};

// A coarse mesh with a sharp ridge: the MLS surface of its vertices rounds the ridge off by
// more than half a cell, so the Newton steps onto the closest triangle are refused there; the
// line's crossing of the mesh still puts every kept cell on the mesh, and no more cells are
// lost than without the mesh.
TEST(Resampling, CellsLandOnTheMeshWhereTheMlsSurfaceMissesIt) {
  const GridMeshScene scene(11, 0.1, [](int i, int) { return i == 5 ? 0.1 : 0.0; });
  ASSERT_TRUE(scene.distance.ok());
  const hf::TriangleMeshDistance &distance = scene.distance.value();
  hf::PatchFrame f;
  f.origin = Vec3(0.1, 0.1, 0.0);
  f.cell_size = 0.02;
  f.width = f.height = 40;  // [0.1, 0.9]^2: away from the mesh's outer border
  auto on_mls = scene.Resample(f, false);
  auto on_mesh = scene.Resample(f, true);
  ASSERT_TRUE(on_mls.ok() && on_mesh.ok());
  double mls_worst = 0.0;
  for (size_t c = 0; c < f.cell_count(); ++c) {
    if (!on_mls.value().mask[c]) continue;
    const int i = int(c % f.width), j = int(c / f.width);
    mls_worst = std::max(mls_worst, distance.Distance(f.PointAt(i, j, on_mls.value().heights[c])));
  }
  EXPECT_GT(mls_worst, 0.5 * f.cell_size);  // the case the crossings are for
  const hf::ResampledGrid &grid = on_mesh.value();
  EXPECT_EQ(grid.counts.on_mesh, grid.counts.resampled);
  EXPECT_GE(grid.counts.resampled, on_mls.value().counts.resampled);
  for (size_t c = 0; c < f.cell_count(); ++c) {
    if (!grid.mask[c]) continue;
    const int i = int(c % f.width), j = int(c / f.width);
    EXPECT_LT(distance.Distance(f.PointAt(i, j, grid.heights[c])), 1e-9) << i << "," << j;
  }
}

// With a mesh the MLS height only starts the walk onto the mesh, so the iteration stops at
// mesh_start_tolerance (a fiftieth of a cell) instead of 1e-6 d_B: fewer projections, and the
// same cells at the same heights (on the mesh, to its walk's tolerance). By default the cells
// take the crossing nearest their start height without any projection: the same cells at the
// same heights again.
TEST(Resampling, AgainstAMeshTheMlsIterationStopsEarlyWithTheSameCells) {
  const GridMeshScene scene(41, 0.025, [](int i, int j) {
    return 0.08 * std::sin(4.0 * 0.025 * i) * std::cos(3.0 * 0.025 * j);
  });
  ASSERT_TRUE(scene.distance.ok());
  hf::PatchFrame f;
  f.origin = Vec3(0.1, 0.1, 0.0);
  f.cell_size = 0.02;
  f.width = f.height = 40;
  hf::ResamplingOptions walk;
  walk.mesh_crossing_from_start = false;
  hf::ResamplingOptions exact = walk;
  exact.mesh_start_tolerance = 0.0;
  auto early = scene.Resample(f, true, walk);
  auto full = scene.Resample(f, true, exact);
  auto direct = scene.Resample(f, true);
  ASSERT_TRUE(early.ok() && full.ok() && direct.ok());
  const hf::ResampledGrid &a = early.value(), &b = full.value(), &d = direct.value();
  EXPECT_GT(a.counts.resampled, f.cell_count() * 9 / 10);
  EXPECT_EQ(a.mask, b.mask);
  EXPECT_EQ(a.mask, d.mask);
  EXPECT_EQ(a.counts.on_mesh, a.counts.resampled);
  EXPECT_EQ(a.counts.from_start, 0u);
  EXPECT_EQ(d.counts.from_start, d.counts.resampled);
  EXPECT_EQ(d.counts.projections, 0u);
  // Here 1.78 against 1.97 projections per cell (dragon at 2 bpp: 1.24 against 2.11).
  EXPECT_LT(a.counts.projections, b.counts.projections * 19 / 20);
  for (size_t c = 0; c < f.cell_count(); ++c) {
    if (!a.mask[c]) continue;
    EXPECT_NEAR(a.heights[c], b.heights[c], 1e-8 * scene.diagonal) << c;
    EXPECT_NEAR(d.heights[c], b.heights[c], 1e-8 * scene.diagonal) << c;
  }
}

TEST(Resampling, InconsistentArgumentsAreErrors) {
  const auto plane = hftest::SamplePlane(1.0, 0.05, 0.0);
  const hf::MlsSurface surface(plane.points);
  hf::PatchFrame f;
  f.width = f.height = 4;
  f.cell_size = 0.25;
  const std::vector<uint8_t> mask(16, 1);
  const std::vector<uint32_t> cluster = {0, 1, 2};
  auto r = hf::ResamplePatch(f, std::vector<uint8_t>(15, 1), surface, plane.points, plane.normals,
                             cluster, 0.05, 1.4, {}, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("mask size"), std::string::npos);
  const PointList copy = plane.points;  // not the surface's own point set
  EXPECT_FALSE(
      hf::ResamplePatch(f, mask, surface, copy, plane.normals, cluster, 0.05, 1.4, {}, 1).ok());
  EXPECT_FALSE(
      hf::ResamplePatch(f, mask, surface, plane.points, plane.normals, {0, 99999}, 0.05, 1.4, {}, 1)
          .ok());
  f.cell_size = 0.0;
  EXPECT_FALSE(
      hf::ResamplePatch(f, mask, surface, plane.points, plane.normals, cluster, 0.05, 1.4, {}, 1)
          .ok());
}

}  // namespace
