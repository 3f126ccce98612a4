#include "hfcore/geometry/derived_normals.h"

#include <cmath>
#include <string>
#include <vector>

#include "hfcore/geometry/neighbours.h"
#include "hfcore/geometry/normals.h"
#include "hfcore/parallel.h"

namespace hf {
namespace {

bool IsFinite(const Vec3 &p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

// One grid row: the unit of parallel work (a single large patch still spreads over threads).
struct RowTask {
  size_t patch;
  int row;
  size_t first_point;  // index of the row's first masked cell in ReconstructPoints order
};

std::vector<RowTask> RowTasks(const PatchSet &set) {
  std::vector<RowTask> tasks;
  size_t point = 0;
  for (size_t k = 0; k < set.patches.size(); ++k) {
    const Patch &patch = set.patches[k];
    const PatchFrame &f = patch.frame;
    for (int j = 0; j < f.height; ++j) {
      size_t masked = 0;
      for (int i = 0; i < f.width; ++i) masked += patch.mask[f.CellIndex(i, j)] != 0;
      if (masked == 0) continue;
      tasks.push_back({k, j, point});
      point += masked;
    }
  }
  return tasks;
}

// Slope of h along one grid axis at `centre` from its neighbours `before` and `after` (each
// null where that cell is outside the grid or the mask).
double Slope(const double *before, double centre, const double *after, double cell_size) {
  if (before && after) return (*after - *before) / (2.0 * cell_size);
  if (after) return (*after - centre) / cell_size;
  if (before) return (centre - *before) / cell_size;
  return 0.0;  // isolated along this axis: take the base plane's orientation
}

// Normals of the masked cells of one row, written from normals[first_point] on.
void RowNormals(const Patch &patch, int j, size_t first_point, PointList *normals) {
  const PatchFrame &f = patch.frame;
  auto height_at = [&](int i, int jj) -> const double * {
    if (i < 0 || i >= f.width || jj < 0 || jj >= f.height) return nullptr;
    const size_t c = f.CellIndex(i, jj);
    return patch.mask[c] ? &patch.heights[c] : nullptr;
  };
  // Tangents u + h_a n and v + h_b n: their cross product expands to the terms below. The sign
  // of det = (u x v) . n turns it to the side n points to (also for a left-handed frame).
  const Vec3 uv = f.u.cross(f.v);
  const Vec3 nu = f.n.cross(f.u);
  const Vec3 vn = f.v.cross(f.n);
  const double side = uv.dot(f.n) < 0.0 ? -1.0 : 1.0;
  size_t out = first_point;
  for (int i = 0; i < f.width; ++i) {
    const double *h = height_at(i, j);
    if (!h) continue;
    const double slope_a = Slope(height_at(i - 1, j), *h, height_at(i + 1, j), f.cell_size);
    const double slope_b = Slope(height_at(i, j - 1), *h, height_at(i, j + 1), f.cell_size);
    Vec3 normal = side * (uv - slope_b * nu - slope_a * vn);
    // normal . n = |det| > 0.5 (Validate), so the length never vanishes. Scaled to the largest
    // component first so that steep slopes do not overflow the squared norm; an infinite
    // slope becomes NaN here, which the caller reports.
    normal /= normal.cwiseAbs().maxCoeff();
    (*normals)[out++] = normal / normal.norm();
  }
}

// PCA normal of the k nearest of `cloud` to q; fewer than 3 neighbours give (0, 0, 1).
Vec3 NeighbourhoodNormal(const PointList &cloud, const KdTree3 &tree, const Vec3 &q,
                         std::vector<Neighbour> *neighbours) {
  tree.Knn(q, static_cast<size_t>(kDerivedNormalNeighbours), neighbours);
  return PcaNormal(cloud, *neighbours);
}

}  // namespace

StatusOr<PointList> DeriveNormals(const PatchSet &patches, const PointList &layer_points,
                                  int threads) {
  HF_RETURN_IF_ERROR(ValidatePatchSet(patches));
  for (size_t p = 0; p < layer_points.size(); ++p) {
    if (!IsFinite(layer_points[p])) {
      return InvalidArgument("derived normals: layer point " + std::to_string(p) +
                             " is not finite");
    }
  }
  const PointList grid_points = ReconstructPoints(patches);
  const size_t grid_count = grid_points.size();
  PointList normals(grid_count + layer_points.size());

  const std::vector<RowTask> rows = RowTasks(patches);
  ParallelFor(rows.size(), threads, [&](size_t r) {
    RowNormals(patches.patches[rows[r].patch], rows[r].row, rows[r].first_point, &normals);
  });
  // Scanned afterwards, in order, so that the reported point does not depend on `threads`.
  for (size_t p = 0; p < grid_count; ++p) {
    if (!IsFinite(normals[p])) {
      return InvalidArgument("derived normals: the height field's slope overflows at point " +
                             std::to_string(p));
    }
  }
  if (layer_points.empty()) return normals;

  // A layer point has no grid: the grid points around it stand for the surface it lies near.
  const bool use_grid = grid_count > 0;
  const PointList &cloud = use_grid ? grid_points : layer_points;
  const KdTree3 tree(cloud);
  ParallelForRange(layer_points.size(), threads, 1024, [&](size_t begin, size_t end) {
    std::vector<Neighbour> neighbours;
    for (size_t p = begin; p < end; ++p) {
      Vec3 normal = NeighbourhoodNormal(cloud, tree, layer_points[p], &neighbours);
      if (neighbours.size() >= 3) {
        // Knn lists the nearest first: its derived normal fixes the sign.
        const Vec3 reference = use_grid ? normals[neighbours[0].index] : Vec3::UnitZ();
        if (normal.dot(reference) < 0.0) normal = -normal;
      }
      normals[grid_count + p] = normal;
    }
  });
  return normals;
}

}  // namespace hf
