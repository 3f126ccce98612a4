#include "hfcore/geometry/parameterization.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "hfcore/geometry/neighbours.h"
#include "hfcore/geometry/rectangle.h"

namespace hf {
namespace {

// Calls visit(cell, dx, dy, d2) for every cell whose centre is closer than `radius` to the
// projection of one of `indices` (every such pair, duplicates included); (dx, dy) = cell centre
// minus projected point, in cells, d2 = dx² + dy².
template <typename Visit>
void ForEachCellNear(const PatchFrame &frame, const PointList &points,
                     const std::vector<uint32_t> &indices, double radius, Visit visit) {
  const double r = radius / frame.cell_size;
  const double r2 = r * r;
  if (!(r > 0.0)) return;
  for (uint32_t index : indices) {
    const Vec2 g = frame.GridCoordinates(points[index]);
    const double i_lo = std::ceil(g.x() - r - 0.5), i_hi = std::floor(g.x() + r - 0.5);
    const double j_lo = std::ceil(g.y() - r - 0.5), j_hi = std::floor(g.y() + r - 0.5);
    const int i0 = static_cast<int>(std::max(0.0, i_lo));
    const int i1 = static_cast<int>(std::min<double>(frame.width - 1, i_hi));
    const int j0 = static_cast<int>(std::max(0.0, j_lo));
    const int j1 = static_cast<int>(std::min<double>(frame.height - 1, j_hi));
    for (int j = j0; j <= j1; ++j) {
      const double dy = j + 0.5 - g.y();
      for (int i = i0; i <= i1; ++i) {
        const double dx = i + 0.5 - g.x();
        const double d2 = dx * dx + dy * dy;
        if (d2 >= r2) continue;
        visit(frame.CellIndex(i, j), dx, dy, d2);
      }
    }
  }
}

// Calls visit(cell index) for every support cell of `frame` once, `seen` a cell_count()
// bitmap (all zero on entry) that records the visited cells.
template <typename Visit>
void ForEachSupportCell(const PatchFrame &frame, const PointList &points,
                        const std::vector<uint32_t> &cluster, double radius,
                        std::vector<uint8_t> *seen, Visit visit) {
  ForEachCellNear(frame, points, cluster, radius, [&](size_t cell, double, double, double) {
    if ((*seen)[cell]) return;
    (*seen)[cell] = 1;
    visit(cell);
  });
}

// Frame data independent of the spacing.
struct BasePlane {
  Vec3 n, u, v;  // u along the rectangle's long side, v = n x u
  Vec3 corner;   // rectangle corner (3D, in the base plane)
  double length_u = 0.0, length_v = 0.0;
};

PatchFrame FrameWithSpacing(const BasePlane &base, double spacing) {
  PatchFrame f;
  f.n = base.n;
  f.u = base.u;
  f.v = base.v;
  f.cell_size = spacing;
  const double w = std::max(1.0, std::ceil(base.length_u / spacing));
  const double h = std::max(1.0, std::ceil(base.length_v / spacing));
  f.width = static_cast<int>(std::min(w, 1e9));
  f.height = static_cast<int>(std::min(h, 1e9));
  // Centre the grid on the rectangle.
  const double pad_u = 0.5 * (f.width * spacing - base.length_u);
  const double pad_v = 0.5 * (f.height * spacing - base.length_v);
  f.origin = base.corner - pad_u * base.u - pad_v * base.v;
  return f;
}

}  // namespace

namespace {

// Octant 0..7 (45-degree sectors counter-clockwise from +x) of a non-zero direction.
int Octant(double x, double y) {
  if (y >= 0.0 && x > 0.0) return y < x ? 0 : 1;
  if (y > 0.0) return y > -x ? 2 : 3;
  if (x < 0.0) return -y < -x ? 4 : 5;
  return -y > x ? 6 : 7;
}

// Longest circular run of empty sectors in an 8-bit occupancy set.
int LongestEmptyRun(uint8_t sectors) {
  if (sectors == 0) return 8;
  int best = 0, run = 0;
  for (int k = 0; k < 16; ++k) {
    if (sectors & (1u << (k & 7))) {
      run = 0;
    } else {
      best = std::max(best, ++run);
    }
  }
  return std::min(best, 8);
}

double SegmentDistance(const Vec2 &c, const Vec2 &a, const Vec2 &b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::max(0.0, std::min(1.0, (c - a).dot(ab) / len2)) : 0.0;
  return (a + t * ab - c).norm();
}

// Distance of c to the convex hull of `points` (0 inside or on it; infinity if empty).
double DistanceOutsideHull(const Vec2 &c, const PointList2 &points) {
  const PointList2 hull = ConvexHull2(points);
  if (hull.empty()) return std::numeric_limits<double>::infinity();
  if (hull.size() == 1) return (hull[0] - c).norm();
  if (hull.size() == 2) return SegmentDistance(c, hull[0], hull[1]);
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < hull.size(); ++k) {
    const Vec2 &a = hull[k], &b = hull[(k + 1) % hull.size()];
    const Vec2 e = b - a, w = c - a;
    if (e.x() * w.y() - e.y() * w.x() < 0.0) inside = false;
    best = std::min(best, SegmentDistance(c, a, b));
  }
  return inside ? 0.0 : best;
}

}  // namespace

SupportTrim MakeSupportTrim(const ParameterizationOptions &options, double density,
                            const std::vector<uint32_t> *foreign, const PointList *normals,
                            const KdTree3 *all_points) {
  SupportTrim trim;
  trim.foreign = foreign;
  trim.normals = normals;
  trim.border_margin = options.trim_support ? options.border_margin_factor * density : -1.0;
  trim.ownership_margin = options.trim_support && options.ownership_margin_factor >= 0.0
                             ? options.ownership_margin_factor * density
                             : -1.0;
  trim.all_points = all_points;
  trim.border_radius = options.border_radius_factor * density;
  return trim;
}

std::vector<uint8_t> ComputeSupportMask(const PatchFrame &frame, const PointList &points,
                                        const std::vector<uint32_t> &cluster, double radius,
                                        const SupportTrim *trim, size_t *untrimmed_cells) {
  std::vector<uint8_t> mask(frame.cell_count(), 0);
  if (untrimmed_cells) *untrimmed_cells = 0;
  if (frame.cell_count() == 0 || !(frame.cell_size > 0.0)) return mask;
  const bool trimming = trim != nullptr && (trim->border_margin >= 0.0 || trim->ownership_margin >= 0.0);
  if (!trimming) {
    std::vector<uint8_t> *seen = &mask;  // the mask itself records what has been visited
    ForEachSupportCell(frame, points, cluster, radius, seen, [](size_t) {});
    if (untrimmed_cells) *untrimmed_cells = static_cast<size_t>(std::count(mask.begin(), mask.end(), 1));
    return mask;
  }
  static const std::vector<uint32_t> kNone;
  const std::vector<uint32_t> &foreign = trim->foreign ? *trim->foreign : kNone;
  const size_t cells = frame.cell_count();
  constexpr float kFar = std::numeric_limits<float>::infinity();
  std::vector<float> own_d2(cells, kFar), foreign_d2;
  std::vector<uint8_t> sectors(cells, 0);
  ForEachCellNear(frame, points, cluster, radius, [&](size_t cell, double dx, double dy, double d2) {
    mask[cell] = 1;
    own_d2[cell] = std::min(own_d2[cell], static_cast<float>(d2));
    if (d2 > 0.0) sectors[cell] |= static_cast<uint8_t>(1u << Octant(-dx, -dy));
  });
  if (untrimmed_cells) *untrimmed_cells = static_cast<size_t>(std::count(mask.begin(), mask.end(), 1));
  if (!foreign.empty()) {
    foreign_d2.assign(cells, kFar);
    ForEachCellNear(frame, points, foreign, radius, [&](size_t cell, double dx, double dy, double d2) {
      if (!mask[cell]) return;
      foreign_d2[cell] = std::min(foreign_d2[cell], static_cast<float>(d2));
      if (d2 > 0.0) sectors[cell] |= static_cast<uint8_t>(1u << Octant(-dx, -dy));
    });
  }
  const double s = frame.cell_size;
  // Seams: the nearer cluster owns the cell (a small overlap keeps the union closed).
  if (trim->ownership_margin >= 0.0 && !foreign.empty()) {
    const double margin = trim->ownership_margin / s;
    for (size_t cell = 0; cell < cells; ++cell) {
      if (!mask[cell] || !(foreign_d2[cell] < kFar)) continue;
      if (std::sqrt(double(own_d2[cell])) > std::sqrt(double(foreign_d2[cell])) + margin)
        mask[cell] = 0;
    }
  }
  // Open borders: a cell with an empty open half-plane of neighbours may lie outside their
  // hull (no run of 3 empty octants: inside for sure); measure how far.
  if (trim->border_margin >= 0.0) {
    const double margin = trim->border_margin / s;
    // On a sample (within the margin, however tilted): inside the margin of the hull.
    const double sure = trim->normals != nullptr ? 0.5 * margin : margin;
    const double margin2 = sure * sure;
    std::vector<size_t> candidates;
    for (size_t cell = 0; cell < cells; ++cell) {
      if (!mask[cell]) continue;
      double nearest2 = own_d2[cell];
      if (!foreign_d2.empty()) nearest2 = std::min<double>(nearest2, foreign_d2[cell]);
      if (nearest2 <= margin2) continue;  // on a sample: within the margin of the hull
      if (LongestEmptyRun(sectors[cell]) >= 3) candidates.push_back(cell);
    }
    if (!candidates.empty()) {
      PointList2 grid_points;
      grid_points.reserve(cluster.size() + foreign.size());
      for (uint32_t index : cluster) grid_points.push_back(frame.GridCoordinates(points[index]));
      for (uint32_t index : foreign) grid_points.push_back(frame.GridCoordinates(points[index]));
      std::vector<uint32_t> point_of;  // grid point -> index in `points`
      point_of.reserve(grid_points.size());
      point_of.insert(point_of.end(), cluster.begin(), cluster.end());
      point_of.insert(point_of.end(), foreign.begin(), foreign.end());
      const KdTree2 tree(grid_points);
      const double r = std::min(radius, trim->border_radius > 0.0 ? trim->border_radius : radius) / s;
      const Vec3 axis = frame.u.cross(frame.v).normalized();
      std::vector<Neighbour> near;
      PointList2 local;
      std::vector<size_t> trimmed;
      std::vector<Neighbour> near_3d;
      for (size_t cell : candidates) {
        const Vec2 c(static_cast<double>(cell % frame.width) + 0.5,
                     static_cast<double>(cell / frame.width) + 0.5);
        tree.Radius(c, r, &near);
        local.clear();
        for (const Neighbour &nb : near) local.push_back(grid_points[nb.index]);
        if (trim->all_points != nullptr && !near.empty()) {
          // Every input point near the cell's place on the surface (at the nearest point's
          // height), facing the patch's way, within r in the plane.
          const Vec3 &p = points[point_of[near.front().index]];
          const Vec3 at = frame.PointAt(static_cast<int>(cell % frame.width),
                                        static_cast<int>(cell / frame.width), frame.HeightOf(p));
          trim->all_points->Radius(at, 2.0 * r * s, &near_3d);
          for (const Neighbour &nb : near_3d) {
            const Vec3 &q = points[nb.index];
            if (trim->normals != nullptr && !((*trim->normals)[nb.index].dot(axis) > 0.0)) continue;
            const Vec2 g = frame.GridCoordinates(q);
            if ((g - c).squaredNorm() <= r * r) local.push_back(g);
          }
        }
        double tilt = 1.0;  // cosine of the surface's tilt at the nearest point
        if (trim->normals != nullptr && !near.empty())
          tilt = std::max(0.5, std::abs((*trim->normals)[point_of[near.front().index]].dot(axis)));
        if (DistanceOutsideHull(c, local) > margin * std::min(1.0, tilt)) trimmed.push_back(cell);
      }
      // A border has the outside beyond it: trimmed cells that no path of trimmed cells joins
      // to a cell outside the untrimmed support (or to the grid's edge) are sampling gaps
      // inside the surface, and stay.
      {
        std::vector<uint8_t> state(cells, 0);  // 1 trimmed, 2 trimmed and joined to the outside
        for (size_t cell : trimmed) state[cell] = 1;
        std::vector<size_t> queue;
        const int w = frame.width, h = frame.height;
        auto outside = [&](int i, int j) {
          return i < 0 || j < 0 || i >= w || j >= h || !mask[size_t(j) * w + i];
        };
        for (size_t cell : trimmed) {
          const int i = static_cast<int>(cell % w), j = static_cast<int>(cell / w);
          if (outside(i - 1, j) || outside(i + 1, j) || outside(i, j - 1) || outside(i, j + 1)) {
            state[cell] = 2;
            queue.push_back(cell);
          }
        }
        for (size_t q = 0; q < queue.size(); ++q) {
          const size_t cell = queue[q];
          const int i = static_cast<int>(cell % w), j = static_cast<int>(cell / w);
          const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
          for (int k = 0; k < 4; ++k) {
            const int ni = i + di[k], nj = j + dj[k];
            if (ni < 0 || nj < 0 || ni >= w || nj >= h) continue;
            const size_t next = size_t(nj) * w + ni;
            if (state[next] == 1) {
              state[next] = 2;
              queue.push_back(next);
            }
          }
        }
        size_t kept = 0;
        for (size_t cell : trimmed)
          if (state[cell] == 2) trimmed[kept++] = cell;
        trimmed.resize(kept);
      }
      // Pinholes are sampling gaps, not borders: a trimmed cell with at least 3 of its 4
      // neighbours in the support stays (cells past a border have at most 2 such neighbours).
      for (size_t cell : trimmed) mask[cell] = 0;
      std::vector<size_t> restore;
      for (size_t cell : trimmed) {
        const int i = static_cast<int>(cell % frame.width), j = static_cast<int>(cell / frame.width);
        const int inside = (i > 0 && mask[cell - 1]) + (i + 1 < frame.width && mask[cell + 1]) +
                           (j > 0 && mask[cell - frame.width]) +
                           (j + 1 < frame.height && mask[cell + frame.width]);
        if (inside >= 3) restore.push_back(cell);
      }
      for (size_t cell : restore) mask[cell] = 1;
    }
  }
  return mask;
}

StatusOr<PatchParameterization> ParameterizeCluster(const PointList &points,
                                                    const std::vector<uint32_t> &cluster,
                                                    const Vec3 &axis,
                                                    const ParameterizationOptions &options,
                                                    double fallback_density,
                                                    const std::vector<uint32_t> *foreign,
                                                    const PointList *normals,
                                                    const KdTree3 *all_points) {
  if (cluster.empty()) return InvalidArgument("parameterization: empty cluster");
  if (!(axis.norm() > 0.0) || !std::isfinite(axis.norm())) {
    return InvalidArgument("parameterization: invalid cone axis");
  }
  if (!(fallback_density > 0.0) || !std::isfinite(fallback_density)) {
    return InvalidArgument("parameterization: fallback density must be positive");
  }
  if (!(options.sampling_scale > 0.0) || !(options.support_radius_factor > 0.0) ||
      options.density_neighbours < 1) {
    return InvalidArgument("parameterization: scale, support radius and neighbours must be > 0");
  }
  for (uint32_t i : cluster) {
    if (i >= points.size()) return InvalidArgument("parameterization: point index out of range");
  }
  PatchParameterization result;
  const size_t count = cluster.size();

  // Base plane through the centroid, orthogonal to the axis; 2D coordinates in (e1, e2).
  Vec3 centroid = Vec3::Zero();
  for (uint32_t i : cluster) centroid += points[i];
  centroid /= static_cast<double>(count);
  const Vec3 n = axis.normalized();
  const Vec3 e1 = n.unitOrthogonal();
  const Vec3 e2 = n.cross(e1);
  PointList2 projected(count);
  for (size_t k = 0; k < count; ++k) {
    const Vec3 d = points[cluster[k]] - centroid;
    projected[k] = Vec2(d.dot(e1), d.dot(e2));
  }

  // Sampling density mu: mean distance to the nearest projected neighbours (self excluded).
  double density = 0.0;
  if (count > 1) {
    KdTree2 tree(projected);
    std::vector<Neighbour> found;
    double sum = 0.0;
    size_t used = 0;
    for (size_t k = 0; k < count; ++k) {
      tree.Knn(projected[k], static_cast<size_t>(options.density_neighbours) + 1, &found);
      double local = 0.0;
      int m = 0;
      for (const Neighbour &nb : found) {
        if (nb.index == k || m == options.density_neighbours) continue;
        local += std::sqrt(nb.sq_dist);
        ++m;
      }
      if (m > 0) {
        sum += local / m;
        ++used;
      }
    }
    if (used > 0) density = sum / static_cast<double>(used);
  }
  if (!(density > 0.0) || !std::isfinite(density)) density = fallback_density;
  result.density = density;
  result.support_radius = options.support_radius_factor * density;
  const SupportTrim trim = MakeSupportTrim(options, density, foreign, normals, all_points);

  // Grid domain: the minimum-area rectangle, long side first.
  const Rectangle2 rect = MinimumAreaRectangle(projected);
  BasePlane base;
  base.n = n;
  base.u = rect.axis_u.x() * e1 + rect.axis_u.y() * e2;
  base.u.normalize();
  base.v = n.cross(base.u);
  base.corner = centroid + rect.corner.x() * e1 + rect.corner.y() * e2;
  base.length_u = rect.length_u;
  base.length_v = rect.length_v;

  // Spacing search: masked(s) ~ area / s^2, so s <- s * sqrt(masked / target), falling back to
  // bisection of the bracket when that stalls (masked(s) is a step function).
  const size_t target = std::max<size_t>(
      1, static_cast<size_t>(std::llround(options.sampling_scale * static_cast<double>(count))));
  result.target_cells = target;
  const double radius = result.support_radius;
  // Area of the support: at least the disc of one point; at most the rectangle grown by it.
  const double area_guess =
      std::max((base.length_u + radius) * (base.length_v + radius), 3.14159 * radius * radius);
  double spacing = std::sqrt(area_guess / static_cast<double>(target));
  // Never let the grid exceed (a quarter of) the cell limit, whatever the search does.
  const double cell_budget = static_cast<double>(kMaxPatchCells / 4);
  const double min_spacing = std::max(std::sqrt(base.length_u * base.length_v / cell_budget),
                                      (base.length_u + base.length_v + radius) / cell_budget);
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();  // masked(lo) > t > masked(hi)
  double best_spacing = spacing;
  size_t best_masked = 0;
  double best_error = std::numeric_limits<double>::infinity();
  std::vector<uint8_t> scratch;
  for (int step = 0; step < std::max(1, options.max_search_steps); ++step) {
    spacing = std::max(spacing, min_spacing);
    const PatchFrame frame = FrameWithSpacing(base, spacing);
    size_t masked = 0;
    if (options.trim_support) {
      const std::vector<uint8_t> mask = ComputeSupportMask(frame, points, cluster, radius, &trim);
      masked = static_cast<size_t>(std::count(mask.begin(), mask.end(), 1));
    } else {
      scratch.assign(frame.cell_count(), 0);
      ForEachSupportCell(frame, points, cluster, radius, &scratch, [&](size_t) { ++masked; });
    }
    const double error = std::abs(static_cast<double>(masked) - static_cast<double>(target));
    if (error < best_error) {
      best_error = error;
      best_spacing = spacing;
      best_masked = masked;
    }
    if (error <= options.count_tolerance * static_cast<double>(target)) break;
    if (masked > target)
      lo = std::max(lo, spacing);
    else
      hi = std::min(hi, spacing);
    double next =
        masked > 0 ? spacing * std::sqrt(static_cast<double>(masked) / target) : spacing * 0.5;
    const bool bracketed = lo > 0.0 && std::isfinite(hi);
    if (bracketed && (next <= lo || next >= hi || step >= 8)) next = 0.5 * (lo + hi);
    if (bracketed && hi - lo <= 1e-12 * hi) break;  // the step cannot be resolved further
    if (next == spacing) break;
    spacing = next;
  }
  result.frame = FrameWithSpacing(base, std::max(best_spacing, min_spacing));
  result.masked_cells = best_masked;
  const Status valid = result.frame.Validate();
  if (!valid.ok())
    return InternalError("parameterization produced a bad frame: " + valid.message());
  return result;
}

}  // namespace hf
