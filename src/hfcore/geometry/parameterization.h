// Parameterization of a cluster over a base plane (paper Section 2.3): the frame of its
// height-field grid and its support mask.
//
// The base plane passes through the cluster's centroid, orthogonal to the cone axis n. The
// grid covers the minimum-area rectangle of the projected points (long side along u, centred
// on it), with square cells of a spacing chosen so that the support mask has about
// sampling_scale * |cluster| cells. A cell is in the support if its centre is closer than
// support_radius_factor * mu to a projected point, mu being the mean distance of the projected
// points to their density_neighbours nearest projected neighbours.
//
// The mask is a function of the frame (ComputeSupportMask), so that the coder can quantize the
// frame and recompute the mask from exactly what the decoder will see.
#ifndef HFCORE_GEOMETRY_PARAMETERIZATION_H_
#define HFCORE_GEOMETRY_PARAMETERIZATION_H_

#include <cstdint>
#include <vector>

#include "hfcore/geometry/neighbours.h"
#include "hfcore/patch.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

struct ParameterizationOptions {
  int density_neighbours = 3;
  double support_radius_factor = 1.5;
  // Masked cells per cluster point: 1 keeps the count, > 1 up-samples, < 1 down-samples.
  double sampling_scale = 1.0;
  // The spacing search stops when |masked - target| <= count_tolerance * target.
  double count_tolerance = 0.02;
  int max_search_steps = 40;
  // Trimming of the support (SupportTrim below), in units of mu. Open borders: a cell whose
  // centre lies farther than border_margin_factor * mu outside the convex hull of the input
  // points within border_radius_factor * mu of it is beyond where the surface ends (a hole, a
  // scan border) and leaves the mask; the small radius keeps concave notches of the border
  // from being bridged (bunny: 1.5 mu left 14 points more than half a spacing past a hole,
  // 1.0 mu leaves 3). Seams: a cell closer by more than
  // ownership_margin_factor * mu to a point of a neighbouring cluster than to its own
  // cluster's points is that cluster's, and leaves the mask too.
  bool trim_support = true;
  double border_margin_factor = 0.25;
  // Negative: no ownership trim (default). Voronoi-like seams are ragged and cost mask bits
  // (dragon: +33 % at 2 bpp) for little gain; the overlap of two patches is one surface twice.
  double ownership_margin_factor = -1.0;
  double border_radius_factor = 1.0;
};

// The points that bound a cluster's support besides its own: points of neighbouring clusters
// on the same side of the surface (indices into the same point list). They stop the mask at a
// seam (ownership) and tell a seam from an open border (the hull test).
struct SupportTrim {
  const std::vector<uint32_t> *foreign = nullptr;  // may be null or empty: no neighbours
  // Oriented unit normals of the point list (optional). Distances in the base plane shrink by
  // the cosine of the surface's tilt against the axis; with normals the border test measures
  // along the surface (the nearest point's tilt), without them in the plane.
  const PointList *normals = nullptr;
  double border_margin = 0.0;     // absolute lengths (factor * mu); < 0 disables the test
  double ownership_margin = 0.0;  // < 0 disables the test
  // Neighbourhood of the hull test (<= the support radius; 0 = the support radius).
  double border_radius = 0.0;
  // All input points (a k-d tree over `points`, optional): the hull test then looks at every
  // input point near the cell that faces the patch's way, not only the cluster and `foreign`,
  // so that a seam whose neighbours `foreign` misses is not taken for an open border.
  const KdTree3 *all_points = nullptr;
};

struct PatchParameterization {
  PatchFrame frame;
  double density = 0.0;         // mu
  double support_radius = 0.0;  // support_radius_factor * mu: the mask radius
  size_t target_cells = 0;      // round(sampling_scale * |cluster|), at least 1
  size_t masked_cells = 0;      // support cells of `frame`
};

// `axis` is the cluster's normal-cone axis (need not be exactly unit). `fallback_density` is
// used for mu when the cluster cannot give one (a single point, or all projections equal);
// it must be positive.
// `foreign`, if given, are the cluster's neighbouring points (SupportTrim::foreign); trimming
// follows options.trim_support.
StatusOr<PatchParameterization> ParameterizeCluster(const PointList &points,
                                                    const std::vector<uint32_t> &cluster,
                                                    const Vec3 &axis,
                                                    const ParameterizationOptions &options,
                                                    double fallback_density,
                                                    const std::vector<uint32_t> *foreign = nullptr,
                                                    const PointList *normals = nullptr,
                                                    const KdTree3 *all_points = nullptr);

// The trim that ParameterizeCluster applied (lengths from the cluster's mu and the options).
SupportTrim MakeSupportTrim(const ParameterizationOptions &options, double density,
                            const std::vector<uint32_t> *foreign,
                            const PointList *normals = nullptr,
                            const KdTree3 *all_points = nullptr);

// Support mask of `frame` (cell_count() entries, row-major): 1 where the cell centre is closer
// than `radius` to the projection of a cluster point onto the frame's (u, v) plane.
// With `trim`, cells beyond an open border or owned by a neighbouring cluster are removed
// (ParameterizationOptions::trim_support); `untrimmed_cells`, if given, receives the count
// of support cells before the trim.
std::vector<uint8_t> ComputeSupportMask(const PatchFrame &frame, const PointList &points,
                                        const std::vector<uint32_t> &cluster, double radius,
                                        const SupportTrim *trim = nullptr,
                                        size_t *untrimmed_cells = nullptr);

}  // namespace hf

#endif  // HFCORE_GEOMETRY_PARAMETERIZATION_H_
