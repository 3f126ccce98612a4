// Normals of the decoded points derived from the decoded geometry itself, so they cost zero
// bits: the decoder computes them from the height fields (and, for the point layer, from the
// grid points around each layer point).
#ifndef HFCORE_GEOMETRY_DERIVED_NORMALS_H_
#define HFCORE_GEOMETRY_DERIVED_NORMALS_H_

#include "hfcore/patch.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

// Neighbours of a layer point whose least-squares plane gives its normal.
constexpr int kDerivedNormalNeighbours = 8;

// Unit normals of the points ReconstructPoints(patches) returns, in that order, followed by
// those of `layer_points` (the point layer's points, which have no grid).
//
// Grid points: the normal of the height field h(a, b) (a, b metric, along u and v) at the
// cell. dh/da by central differences where both neighbours along u are masked, one-sided
// where only one is, 0 where neither is; likewise dh/db along v. The normal is the cross
// product of the tangents u + dh/da n and v + dh/db n, on the side n points to; for an
// orthonormal frame that is normalize(-dh/da u - dh/db v + n), and it stays the true normal of
// the reconstructed surface for quantized, not quite orthogonal axes.
//
// Layer points: the PCA normal of the kDerivedNormalNeighbours nearest grid points, turned to
// agree with the derived normal of the nearest grid point. Without grid points the layer's
// own points are the neighbourhood and the normal is turned towards +z. Fewer than 3
// neighbours give (0, 0, 1).
//
// The result does not depend on `threads` (<= 0: all cores). Errors: an invalid patch set
// (ValidatePatchSet), non-finite layer points, heights so large that a slope overflows.
StatusOr<PointList> DeriveNormals(const PatchSet &patches, const PointList &layer_points,
                                  int threads);

}  // namespace hf

#endif  // HFCORE_GEOMETRY_DERIVED_NORMALS_H_
