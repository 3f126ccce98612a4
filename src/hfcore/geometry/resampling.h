// Resampling of a patch's height field on the MLS surface of the whole input (paper
// Section 2.3, last paragraph).
//
// For every support cell, the height h is sought at which the point on the line
// x(h) = cell centre + h * n lies on the MLS surface: project x(h), intersect the line with the
// tangent plane at the projection, repeat (a Newton iteration). The start is the intersection
// of the line with the tangent plane of the nearest cluster point (in projection), so that the
// iteration finds the sheet the cluster samples and not another one above or below it. A cell
// is accepted when |x(h) - P(x(h))| <= tolerance * d_B (with a reference mesh: when near enough
// to start the walk onto the mesh, which then sets the height). Cells are removed from the mask
// when the iteration does not converge or becomes non-finite, when the point ends far from every
// cluster point (outside the patch), or when the surface there faces away from the patch axis
// by more than max_normal_angle_degrees (the line went round a crease onto a side or back face:
// no longer a height field over this plane).
#ifndef HFCORE_GEOMETRY_RESAMPLING_H_
#define HFCORE_GEOMETRY_RESAMPLING_H_

#include <cstdint>
#include <vector>

#include "hfcore/geometry/mls.h"
#include "hfcore/mesh_distance.h"
#include "hfcore/patch.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

struct ResamplingOptions {
  int max_iterations = 12;
  double tolerance = 1e-6;  // times the bounding-box diagonal d_B
  // A cell whose iteration does not reach `tolerance` keeps its best iterate if that lies
  // within approximate_tolerance * d_B of the MLS surface (sharp features and thin parts, where
  // the MLS projection wobbles): a point a little off the surface costs far less than the hole
  // a dropped cell leaves. 1e-5 d_B is the accuracy every resampled point is promised.
  double approximate_tolerance = 1e-5;
  // With a reference mesh the MLS height only starts the walk along the cell's line onto the
  // mesh, which sets the height: a projection this close (times the cell side) is near enough
  // to start it, one Newton step further, instead of iterating to `tolerance` (dragon at 2 bpp:
  // 2.11 projections per cell -> 1.24, the same error to the mesh).
  double mesh_start_tolerance = 0.02;
  // With a reference mesh, a cell takes the line's crossing of the mesh nearest its start
  // height (within reach, on a face turned like the patch) without any MLS projection; the MLS
  // walk above runs only where there is none (thin parts, creases, borders). The MLS height
  // only picked the crossing, and the start picks the same one almost everywhere (dragon at
  // 2 bpp: 98.6 % of the cells, resampling 1.05 -> 0.31 s, e_mesh_sym 0.754 -> 0.753).
  bool mesh_crossing_from_start = true;
  // A resampled point farther than this times mu from every cluster point left the patch.
  double max_distance_factor = 2.5;
  // Steepest surface a patch may sample: the angle between the patch axis and the surface
  // normal (oriented like the nearest input normal) at the resampled point.
  double max_normal_angle_degrees = 85.0;
};

struct ResamplingCounts {
  size_t resampled = 0;      // cells kept
  size_t approximate = 0;    // of those, kept at their best iterate (approximate_tolerance)
  size_t not_converged = 0;  // dropped: no convergence in max_iterations, or MLS failure
  size_t non_finite = 0;     // dropped: the iteration produced inf/nan
  size_t outside = 0;        // dropped: too far from the cluster
  size_t steep = 0;          // dropped: surface steeper than max_normal_angle_degrees
  size_t off_mesh = 0;       // dropped: no crossing of the reference mesh near the MLS height
  size_t projections = 0;    // MLS projections computed (cost measure)
  size_t on_mesh = 0;        // of the kept cells, moved onto the reference mesh
  size_t from_start = 0;     // of those, at the crossing nearest the start height (no MLS)
  size_t dropped() const { return not_converged + non_finite + outside + steep + off_mesh; }
  void Add(const ResamplingCounts &o);
};

struct ResampledGrid {
  std::vector<uint8_t> mask;    // the input mask minus the dropped cells
  std::vector<double> heights;  // 0 outside the mask
  ResamplingCounts counts;
};

// `surface` is the MLS surface of `points`; `normals` are their oriented normals (start values,
// facing test); `cluster` indexes both; `mask` has frame.cell_count() entries; `density` is the
// cluster's mu. Deterministic for any thread count. Errors only for inconsistent arguments.
// `mesh`, if given and not empty, is the surface the points sample (the input's faces): each
// cell's height found on the MLS surface is then moved along the cell's line onto the mesh
// (Newton steps on the closest triangle's plane, at most half a cell; else the line's nearest
// crossing of a face turned like the patch within max(mu, 2 cells)), so that the resampled
// points lie on the original surface rather than on its MLS smoothing. Cells with no such
// crossing are dropped (off_mesh); see docs/geometry.md, "On the mesh".
StatusOr<ResampledGrid> ResamplePatch(const PatchFrame &frame, const std::vector<uint8_t> &mask,
                                      const MlsSurface &surface, const PointList &points,
                                      const PointList &normals,
                                      const std::vector<uint32_t> &cluster, double density,
                                      double bbox_diagonal, const ResamplingOptions &options,
                                      int threads, const TriangleMeshDistance *mesh = nullptr);

}  // namespace hf

#endif  // HFCORE_GEOMETRY_RESAMPLING_H_
