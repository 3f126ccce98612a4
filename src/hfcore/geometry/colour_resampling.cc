#include "hfcore/geometry/colour_resampling.h"

#include <algorithm>
#include <cmath>

#include "hfcore/colour_space.h"
#include "hfcore/geometry/neighbours.h"
#include "hfcore/parallel.h"

namespace hf {

int ColourNeighbours(size_t sources, size_t targets) {
  const double per_target =
      static_cast<double>(sources) / static_cast<double>(std::max<size_t>(1, targets));
  return static_cast<int>(std::clamp(std::lround(4.0 * per_target), 6l, 48l));
}

StatusOr<PointList> ResampleColours(const PointList &sources, const PointList &source_rgb,
                                    const PointList &targets, int neighbours, int threads) {
  if (sources.empty()) return InvalidArgument("colour resampling: no input points");
  if (source_rgb.size() != sources.size())
    return InvalidArgument("colour resampling: one colour per input point needed");
  if (neighbours < 1) return InvalidArgument("colour resampling: at least one neighbour needed");
  for (size_t i = 0; i < sources.size(); ++i)
    if (!sources[i].allFinite() || !source_rgb[i].allFinite())
      return InvalidArgument("colour resampling: non-finite input point or colour");
  for (const Vec3 &t : targets)
    if (!t.allFinite()) return InvalidArgument("colour resampling: non-finite point");
  PointList ycbcr(source_rgb.size());
  for (size_t i = 0; i < source_rgb.size(); ++i) ycbcr[i] = Bt709YCbCr(source_rgb[i]);
  const KdTree3 tree(sources);
  PointList out(targets.size());
  ParallelForRange(targets.size(), threads, 1024, [&](size_t begin, size_t end) {
    std::vector<Neighbour> near;
    for (size_t i = begin; i < end; ++i) {
      tree.Knn(targets[i], static_cast<size_t>(neighbours), &near);
      const double reach = near.back().sq_dist;
      Vec3 sum = Vec3::Zero();
      double weights = 0;
      for (const Neighbour &n : near) {
        // All at one distance (or one neighbour): a plain mean.
        const double w = reach > 0 ? std::exp(-2.0 * n.sq_dist / reach) : 1.0;
        sum += w * ycbcr[n.index];
        weights += w;
      }
      out[i] = sum / weights;
    }
  });
  return out;
}

StatusOr<PointList> ResampleColoursByNearest(const PointList &sources, const PointList &source_rgb,
                                             const PointList &targets, int threads) {
  if (sources.empty()) return InvalidArgument("colour resampling: no input points");
  if (source_rgb.size() != sources.size())
    return InvalidArgument("colour resampling: one colour per input point needed");
  for (size_t i = 0; i < sources.size(); ++i)
    if (!sources[i].allFinite() || !source_rgb[i].allFinite())
      return InvalidArgument("colour resampling: non-finite input point or colour");
  for (const Vec3 &t : targets)
    if (!t.allFinite()) return InvalidArgument("colour resampling: non-finite point");
  PointList out(targets.size());
  if (targets.empty()) return out;
  PointList ycbcr(source_rgb.size());
  for (size_t i = 0; i < source_rgb.size(); ++i) ycbcr[i] = Bt709YCbCr(source_rgb[i]);
  // Each source's nearest target (in parallel), then the sums in source order, so that the
  // result does not depend on the thread count.
  std::vector<uint32_t> nearest_target(sources.size());
  {
    const KdTree3 target_tree(targets);
    ParallelForRange(sources.size(), threads, 1024, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) nearest_target[i] = target_tree.Nearest(sources[i]).index;
    });
  }
  const KdTree3 source_tree(sources);
  const double w_source = 1.0 / static_cast<double>(sources.size());
  const double w_target = 1.0 / static_cast<double>(targets.size());
  std::vector<double> weight(targets.size(), w_target);
  ParallelForRange(targets.size(), threads, 1024, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) out[i] = w_target * ycbcr[source_tree.Nearest(targets[i]).index];
  });
  for (size_t i = 0; i < sources.size(); ++i) {
    out[nearest_target[i]] += w_source * ycbcr[i];
    weight[nearest_target[i]] += w_source;
  }
  for (size_t i = 0; i < targets.size(); ++i) out[i] /= weight[i];
  return out;
}

}  // namespace hf
