// Which input points go into the point layer (coding/point_layer_encoder.h), and at what
// quantization: rate-distortion against the patches' cut.
//
// An input point farther than a cell from every resampled point and from their MLS surface
// is not carried by the patches (isolated returns, vegetation, wires, outliers, parts too thin
// or small for a patch). Left
// out, it costs its squared distance d^2 to the decoded surface (the MLS surface of the
// patches' points, which spans gaps between cells and small holes); in the layer, its cell's
// quantization error s^2/4 and the bits R the layer spends per point. At the wavelet cut a
// unit of squared error costs lambda bits (rate_allocation.h), so the point goes in where
// lambda * (d^2 - s^2/4) > R. The cell side s is where halving it no longer pays: it costs 3
// bits per point and removes 3 s^2 / 16, so s would be halved while s > 4 / sqrt(lambda); but
// the MLS surfaces the metrics compare average a cell's error over its neighbours, and an
// octave coarser measured better (autzen_lidar at 4 bpp: E_rms 1.89 -> 1.71; even at 3 and
// 8 bpp), so s is the largest power of two <= 8 / sqrt(lambda). With lambda = 0 (every pass
// coded) every uncovered point goes in at the finest bit plane's step.
#ifndef HFCORE_POINT_LAYER_H_
#define HFCORE_POINT_LAYER_H_

#include <cstdint>
#include <vector>

#include "hfcore/coding/syntax.h"
#include "hfcore/heap.h"
#include "hfcore/patch.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

// The layer's cell side 2^e for the cut's lambda (above); the finest bit plane's at lambda 0.
int LayerStepExponent(double lambda, const StreamHeader &stream);
// Bits per layer point before any is measured (airborne LiDAR at 1-8 bpp: 12-20).
constexpr double kLayerBitsPerPointGuess = 18.0;

struct PointLayerChoice {
  std::vector<uint8_t> section;  // the encoded layer (one byte if empty)
  PointList decoded;             // the layer's points as the decoder returns them
  size_t uncovered = 0;          // input points farther than a cell from the patches' surface
  size_t chosen = 0;             // of those, coded in the layer (before merging per cell)
  int step_exponent = 0;
  double bits_per_point = 0;     // of the layer, per decoded point
};

// The input points the patches leave uncovered (above), each with its squared distance to
// the decoded surface and its nearest patch's cell side. They depend on the patches only, not
// on the cut, so a caller that tries several cuts of one patch set finds them once.
struct UncoveredPoints {
  struct Point {
    uint32_t index;  // into the input
    double sq_dist;  // to the nearest resampled point or, if nearer, their MLS surface
    double cell;     // cell side of the nearest resampled point's patch
  };
  std::vector<Point> points;
  // What FindUncoveredPointsWithout needs of this set: the input points whose nearest
  // resampled point lies in a patch of at most `tracked_patch_points` source points, with
  // that patch (8 bytes each; dragon at 2 bpp has 11,000), and the first test's candidates
  // (farther than their nearest point's cell) with theirs, before the surface spared some.
  // Empty where nothing was tracked.
  struct Tracked {
    uint32_t index;  // into the input
    uint32_t patch;
  };
  struct Candidate {
    Point point;
    uint32_t patch;
  };
  // In pages of their own (kept in the grid search's memo while large buffers come and go):
  // from the heap, they and their blocks raised dragon's peak at 2 bpp by 2 MB for 0.2 MB of
  // entries; from pages by about 0.8 MB.
  uint32_t tracked_patch_points = 0;
  std::vector<Tracked, PageAllocator<Tracked>> near_tracked;
  std::vector<Candidate, PageAllocator<Candidate>> candidates;
};

// `resampled` are the patches' points in ReconstructPoints order, `patch_of_point` their
// patches. Patches of up to `track_patch_points` source points are tracked for
// FindUncoveredPointsWithout (0: none).
UncoveredPoints FindUncoveredPoints(const PointList &input, const PatchSet &patches,
                                    const PointList &resampled,
                                    const std::vector<uint32_t> &patch_of_point, int threads,
                                    uint32_t track_patch_points = 0);

// FindUncoveredPoints for the patches of `full` whose `drop` flags are 0 (`patches`, in
// their order; `resampled` and `patch_of_point` theirs), from what was found for all of
// `full` (`found`): an input point whose nearest resampled point is kept keeps it, so only
// those nearest to a dropped patch are searched again. The same result as a search of the
// subset, but for exact ties of distance between patches. Fails if a dropped patch was not
// tracked.
StatusOr<UncoveredPoints> FindUncoveredPointsWithout(
    const PointList &input, const PatchSet &full, const UncoveredPoints &found,
    const std::vector<uint8_t> &drop, const PatchSet &patches, const PointList &resampled,
    const std::vector<uint32_t> &patch_of_point, int threads);

// `uncovered` as FindUncoveredPoints gives them for the patches of the cut. `lambda` is the
// cut's bits per unit of squared error (0: lossless). The layer takes at most `max_bytes`:
// lambda is the price of the last wavelet bit, and a layer that takes much of the wavelet
// budget would raise it. Over that, its cells grow first (up to two octaves), then the points
// of least gain are left out.
// `step_offset` octaves are added to the cell side the price gives (-1: twice as fine).
StatusOr<PointLayerChoice> ChoosePointLayer(const StreamHeader &stream, const PointList &input,
                                            const UncoveredPoints &uncovered, double lambda,
                                            size_t max_bytes, int step_offset = 0);

}  // namespace hf

#endif  // HFCORE_POINT_LAYER_H_
