#include "hfcore/geometry/resampling.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hfcore/geometry/neighbours.h"
#include "hfcore/parallel.h"

namespace hf {
namespace {

enum class CellOutcome : uint8_t {
  kEmpty,
  kResampled,
  kNotConverged,
  kNonFinite,
  kOutside,
  kSteep,
  kOffMesh
};

bool IsFinite(const Vec3 &p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

}  // namespace

void ResamplingCounts::Add(const ResamplingCounts &o) {
  resampled += o.resampled;
  approximate += o.approximate;
  not_converged += o.not_converged;
  non_finite += o.non_finite;
  outside += o.outside;
  steep += o.steep;
  off_mesh += o.off_mesh;
  projections += o.projections;
  on_mesh += o.on_mesh;
  from_start += o.from_start;
}

StatusOr<ResampledGrid> ResamplePatch(const PatchFrame &frame, const std::vector<uint8_t> &mask,
                                      const MlsSurface &surface, const PointList &points,
                                      const PointList &normals,
                                      const std::vector<uint32_t> &cluster, double density,
                                      double bbox_diagonal, const ResamplingOptions &options,
                                      int threads, const TriangleMeshDistance *mesh) {
  HF_RETURN_IF_ERROR(frame.Validate());
  const size_t cells = frame.cell_count();
  if (mask.size() != cells) return InvalidArgument("resampling: mask size does not match grid");
  if (&surface.points() != &points || normals.size() != points.size()) {
    return InvalidArgument("resampling: surface, points and normals must be the same set");
  }
  for (uint32_t i : cluster) {
    if (i >= points.size()) return InvalidArgument("resampling: cluster index out of range");
  }
  if (!(density > 0.0) || !(bbox_diagonal > 0.0)) {
    return InvalidArgument("resampling: density and bounding-box diagonal must be positive");
  }
  ResampledGrid out;
  out.mask.assign(cells, 0);
  out.heights.assign(cells, 0.0);
  if (cluster.empty()) return out;

  // Cluster points in grid coordinates (start values) and in 3D (the outside test).
  PointList2 grid_points(cluster.size());
  PointList cluster_points(cluster.size());
  for (size_t k = 0; k < cluster.size(); ++k) {
    cluster_points[k] = points[cluster[k]];
    grid_points[k] = frame.GridCoordinates(cluster_points[k]);
  }
  const KdTree2 grid_tree(grid_points);
  const KdTree3 cluster_tree(cluster_points);
  const double tolerance = options.tolerance * bbox_diagonal;
  const double max_distance = options.max_distance_factor * density;
  const double max_distance2 = max_distance * max_distance;
  const Vec3 axis = frame.n.normalized();
  const double min_facing =
      std::cos(options.max_normal_angle_degrees * 3.14159265358979323846 / 180.0);
  // Lines at a grazing angle to the tangent plane give no usable intersection.
  const double min_crossing = 0.5 * std::max(min_facing, 0.01);

  std::vector<CellOutcome> outcome(cells, CellOutcome::kEmpty);
  std::vector<uint32_t> projections(cells, 0);
  // snapped: 1 on the mesh, 2 at the crossing nearest the start height.
  std::vector<uint8_t> approximate(cells, 0), snapped(cells, 0);
  const bool use_mesh = mesh != nullptr && !mesh->empty();
  const double start_tolerance =
      use_mesh ? std::max(tolerance, options.mesh_start_tolerance * frame.cell_size) : tolerance;
  const double mesh_tolerance = 1e-9 * bbox_diagonal;
  // How far from the MLS height a line crossing of the mesh is still this cell's sample.
  const double line_reach = std::max(density, 2.0 * frame.cell_size);
  // A crease cell off the mesh by more than this has no sample of it either.
  const double crease_reach2 = 0.0625 * frame.cell_size * frame.cell_size;
  ParallelForRange(cells, threads, 256, [&](size_t begin, size_t end) {
    uint32_t hint = TriangleMeshDistance::kNoHint;
    std::vector<TriangleMeshDistance::LineHit> hits;
    for (size_t cell = begin; cell < end; ++cell) {
      if (!mask[cell]) continue;
      const int i = static_cast<int>(cell % frame.width);
      const int j = static_cast<int>(cell / frame.width);
      const Vec3 centre = frame.CellCentre(i, j);

      // Start: the tangent plane of the nearest cluster point, crossed by the cell's line.
      const Neighbour nearest = grid_tree.Nearest(Vec2(i + 0.5, j + 0.5));
      const Vec3 &p = cluster_points[nearest.index];
      const Vec3 &np = normals[cluster[nearest.index]];
      double h = frame.HeightOf(p);
      const double cross = axis.dot(np);
      if (std::abs(cross) > 0.3) {
        const double start = (p - centre).dot(np) / cross;
        if (std::abs(start - h) <= 2.0 * frame.cell_size) h = start;
      }
      const double start_h = h;

      // Where the line crosses the mesh near h0 on a face turned like the patch: the
      // crossing nearest h0 into *h_out (its normal, oriented like the input's, into *n_out).
      auto cross_mesh = [&](double h0, double *h_out, Vec3 *n_out) {
        hits.clear();
        mesh->LineHits(frame.PointAt(i, j, 0.0), frame.n, h0 - line_reach, h0 + line_reach, &hits);
        double best_gap = std::numeric_limits<double>::infinity();
        for (const TriangleMeshDistance::LineHit &hit : hits) {
          const double gap = std::abs(hit.t - h0);
          if (!(gap < best_gap)) continue;
          const Vec3 x = frame.PointAt(i, j, hit.t);
          Vec3 n = hit.normal;
          if (n.dot(normals[surface.tree().Nearest(x).index]) < 0.0) n = -n;
          if (n.dot(axis) < min_facing) continue;
          best_gap = gap;
          *h_out = hit.t;
          *n_out = n;
        }
        return std::isfinite(best_gap);
      };

      CellOutcome result = CellOutcome::kNotConverged;
      Vec3 surface_normal = Vec3::Zero();
      double best_h = 0.0, best_offset = std::numeric_limits<double>::infinity();
      Vec3 best_normal = Vec3::Zero();
      // On a mesh the sample is where the cell's line crosses it: taken straight from the start
      // height where a crossing lies within reach, without the MLS iteration (whose height only
      // served to pick the crossing, and to start Newton steps onto it). The iteration stays for
      // the rest (no crossing near the start: thin parts, creases, borders).
      const bool direct_hit = use_mesh && options.mesh_crossing_from_start &&
                              cross_mesh(start_h, &h, &surface_normal);
      if (direct_hit) {
        result = CellOutcome::kResampled;
        snapped[cell] = 2;
      }
      for (int it = 0; !direct_hit && it < options.max_iterations; ++it) {
        const Vec3 x = frame.PointAt(i, j, h);
        // The line's later steps are near the first: its neighbours can serve them.
        const MlsProjection proj = surface.Project(x, /*continue_previous=*/it > 0);
        ++projections[cell];
        if (!proj.ok || !IsFinite(proj.point) || !IsFinite(proj.normal)) break;
        const Vec3 offset = proj.point - x;
        const double offset_length = offset.norm();
        if (offset_length <= start_tolerance) {
          result = CellOutcome::kResampled;
          surface_normal = proj.normal;
          const double dn = axis.dot(proj.normal);
          if (offset_length > tolerance && std::abs(dn) >= min_crossing)
            h += offset.dot(proj.normal) / dn;
          break;
        }
        if (offset_length < best_offset) {
          best_offset = offset_length;
          best_h = h;
          best_normal = proj.normal;
        }
        const double dn = axis.dot(proj.normal);
        if (!(std::abs(dn) >= min_crossing)) break;
        h += offset.dot(proj.normal) / dn;
        if (!std::isfinite(h)) {
          result = CellOutcome::kNonFinite;
          break;
        }
      }
      if (!direct_hit && result == CellOutcome::kNotConverged &&
          best_offset <= options.approximate_tolerance * bbox_diagonal) {
        result = CellOutcome::kResampled;
        approximate[cell] = 1;
        h = best_h;
        surface_normal = best_normal;
      }
      double crease_h = std::numeric_limits<double>::quiet_NaN(), crease_sq = 0.0;
      if (!direct_hit && result == CellOutcome::kResampled && use_mesh) {
        // Onto the mesh along the cell's line: the plane of the closest triangle is crossed
        // exactly in one step when the closest point is inside that triangle.
        double hm = h;
        bool done = false;
        for (int it = 0; it < 6; ++it) {
          const Vec3 x = frame.PointAt(i, j, hm);
          const MeshClosestPoint cp = mesh->ClosestPointNear(x, &hint);
          const Vec3 d = cp.point - x;
          const double len = std::sqrt(cp.sq_distance);
          if (!(len > mesh_tolerance)) {
            done = std::isfinite(len);
            break;
          }
          const double along = axis.dot(d) / len;
          if (std::abs(along) < 0.3) break;  // grazing: the line runs along the mesh
          hm += len / along;
          if (!std::isfinite(hm)) break;
        }
        if (done && std::abs(hm - h) <= 0.5 * frame.cell_size) {
          h = hm;
          snapped[cell] = 1;
        } else if (!done && std::isfinite(hm) && std::abs(hm - h) <= 0.5 * frame.cell_size) {
          // Not converged (an edge or vertex of a crease): the nearer of the last iterate and
          // the MLS height, unless a line crossing below does better.
          const double sq = mesh->ClosestPointNear(frame.PointAt(i, j, hm), &hint).sq_distance;
          if (sq <= mesh->ClosestPointNear(frame.PointAt(i, j, h), &hint).sq_distance) {
            crease_h = hm;
            crease_sq = sq;
          }
        }
      }
      if (use_mesh && !snapped[cell] && result != CellOutcome::kNonFinite) {
        // The MLS surface missed the mesh by more than half a cell (thin parts, coarse meshes)
        // or did not converge: where the line crosses the mesh near the MLS height (or the
        // start) on a face turned like the patch, that crossing is the sample.
        const double h0 = result == CellOutcome::kResampled ? h
                          : std::isfinite(best_offset)      ? best_h
                                                            : start_h;
        if (cross_mesh(h0, &h, &surface_normal)) {
          result = CellOutcome::kResampled;
          approximate[cell] = 0;
          snapped[cell] = 1;
        } else if (std::isfinite(crease_h) && crease_sq <= crease_reach2) {
          h = crease_h;
        } else if (result == CellOutcome::kResampled) {
          // No crossing near: the MLS surface bridges a gap the mesh leaves (between thin
          // parts, past a border); no sample of the mesh belongs here.
          result = CellOutcome::kOffMesh;
        }
      }
      if (result == CellOutcome::kResampled) {
        const Vec3 x = frame.PointAt(i, j, h);
        // The MLS normal's sign is arbitrary: orient it like the nearest input normal.
        const Neighbour nearest_input = surface.tree().Nearest(x);
        double facing = surface_normal.dot(axis);
        if (surface_normal.dot(normals[nearest_input.index]) < 0.0) facing = -facing;
        if (cluster_tree.Nearest(x).sq_dist > max_distance2) {
          result = CellOutcome::kOutside;
        } else if (facing < min_facing) {
          result = CellOutcome::kSteep;
        }
      }
      outcome[cell] = result;
      if (result == CellOutcome::kResampled) out.heights[cell] = h;
    }
  });
  for (size_t cell = 0; cell < cells; ++cell) {
    out.counts.projections += projections[cell];
    switch (outcome[cell]) {
      case CellOutcome::kEmpty:
        break;
      case CellOutcome::kResampled:
        out.mask[cell] = 1;
        ++out.counts.resampled;
        out.counts.approximate += approximate[cell];
        out.counts.on_mesh += snapped[cell] != 0;
        out.counts.from_start += snapped[cell] == 2;
        break;
      case CellOutcome::kNotConverged:
        ++out.counts.not_converged;
        break;
      case CellOutcome::kNonFinite:
        ++out.counts.non_finite;
        break;
      case CellOutcome::kOutside:
        ++out.counts.outside;
        break;
      case CellOutcome::kSteep:
        ++out.counts.steep;
        break;
      case CellOutcome::kOffMesh:
        ++out.counts.off_mesh;
        break;
    }
  }
  return out;
}

}  // namespace hf
