// Colours at the resampled points: each decoded point (a grid cell's surface point, or a point
// of the point layer) gets a kernel-weighted average of the input colours around it, in BT.709
// Y'CbCr (colour_metrics.h), the space the colour planes are coded in (docs/colour.md).
#ifndef HFCORE_GEOMETRY_COLOUR_RESAMPLING_H_
#define HFCORE_GEOMETRY_COLOUR_RESAMPLING_H_

#include <vector>

#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

// Neighbours averaged per target point for a grid of `targets` points over `sources` input
// points: about four input points per target's cell (the kernel reaches about a cell around
// it), at least 6, at most 48.
int ColourNeighbours(size_t sources, size_t targets);

// Per target point, the Y'CbCr (8-bit scale, Cb and Cr offset by 128) of the `neighbours`
// nearest source points' R'G'B' colours (0..255), averaged with Gaussian weights
// exp(-2 d^2 / d_k^2), d_k the distance to the farthest of them: the cell's colour is the mean
// of the surface around it, which is what minimises the colour error of the input points that
// have the cell as their nearest decoded point. Errors: InvalidArgument for counts that do not
// match, no sources, or non-finite values.
StatusOr<PointList> ResampleColours(const PointList &sources, const PointList &source_rgb,
                                    const PointList &targets, int neighbours, int threads = 0);

// Per target point, the mean Y'CbCr of the source points it stands for in the colour metric
// (colour_metrics.h, nearest point both ways): the sources whose nearest target it is, each
// weighted 1 / sources, and its own nearest source, weighted 1 / targets; the least sum of
// the two directions' mean squared errors for these positions. Where the targets are denser
// than the sources most take their nearest source's colour; where sparser, the mean of the
// sources around them. Errors as ResampleColours.
StatusOr<PointList> ResampleColoursByNearest(const PointList &sources, const PointList &source_rgb,
                                             const PointList &targets, int threads = 0);

}  // namespace hf

#endif  // HFCORE_GEOMETRY_COLOUR_RESAMPLING_H_
