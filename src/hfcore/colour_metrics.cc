#include "hfcore/colour_metrics.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hfcore/geometry/neighbours.h"
#include "hfcore/parallel.h"

namespace hf {
namespace {

constexpr size_t kGrain = 4096;

// Per channel, the mean squared difference of every point of `from`'s colour against that of
// its nearest point in `to`.
std::array<double, 3> NearestColourMse(const PointList &from, const PointList &from_ycc,
                                       const KdTree3 &to_tree, const PointList &to_ycc,
                                       int threads) {
  std::vector<Vec3> squared(from.size());
  ParallelForRange(from.size(), threads, kGrain, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const Neighbour nn = to_tree.Nearest(from[i]);
      squared[i] = (from_ycc[i] - to_ycc[nn.index]).cwiseAbs2();
    }
  });
  // Summed in index order: the result does not depend on the thread count.
  Vec3 sum = Vec3::Zero();
  for (const Vec3 &s : squared) sum += s;
  sum /= static_cast<double>(from.size());
  return {sum[0], sum[1], sum[2]};
}

Status CheckSet(const PointList &points, const PointList &rgb, const char *name) {
  if (points.empty()) return InvalidArgument(std::string("colour metrics: the ") + name + " set is empty");
  if (rgb.size() != points.size())
    return InvalidArgument(std::string("colour metrics: the ") + name + " set has " +
                           std::to_string(rgb.size()) + " colours for " +
                           std::to_string(points.size()) + " points");
  for (size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite() || !rgb[i].allFinite())
      return InvalidArgument(std::string("colour metrics: the ") + name +
                             " set has a non-finite coordinate or colour");
  return Status::Ok();
}

PointList ToYCbCr(const PointList &rgb) {
  PointList out(rgb.size());
  for (size_t i = 0; i < rgb.size(); ++i) out[i] = Bt709YCbCr(rgb[i]);
  return out;
}

}  // namespace

StatusOr<ColourErrors> ComputeColourErrors(const PointList &original,
                                           const PointList &original_rgb,
                                           const PointList &decoded, const PointList &decoded_rgb,
                                           int threads) {
  HF_RETURN_IF_ERROR(CheckSet(original, original_rgb, "original"));
  HF_RETURN_IF_ERROR(CheckSet(decoded, decoded_rgb, "decoded"));
  const PointList original_ycc = ToYCbCr(original_rgb), decoded_ycc = ToYCbCr(decoded_rgb);
  const KdTree3 original_tree(original), decoded_tree(decoded);
  ColourErrors e;
  e.mse_decoded_to_original =
      NearestColourMse(decoded, decoded_ycc, original_tree, original_ycc, threads);
  e.mse_original_to_decoded =
      NearestColourMse(original, original_ycc, decoded_tree, decoded_ycc, threads);
  for (int c = 0; c < 3; ++c) {
    const double mse = std::max(e.mse_decoded_to_original[c], e.mse_original_to_decoded[c]);
    e.psnr[c] = mse > 0.0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : INFINITY;
  }
  return e;
}

StatusOr<ColourErrors> ComputeExactColourBound(const PointList &original,
                                              const PointList &original_rgb,
                                              const PointList &decoded, int threads) {
  HF_RETURN_IF_ERROR(CheckSet(original, original_rgb, "original"));
  for (const Vec3 &p : decoded)
    if (!p.allFinite()) return InvalidArgument("colour metrics: the decoded set has a non-finite coordinate");
  if (decoded.empty()) return InvalidArgument("colour metrics: the decoded set is empty");
  const KdTree3 tree(original);
  PointList nearest_rgb(decoded.size());
  ParallelForRange(decoded.size(), threads, kGrain, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) nearest_rgb[i] = original_rgb[tree.Nearest(decoded[i]).index];
  });
  return ComputeColourErrors(original, original_rgb, decoded, nearest_rgb, threads);
}

}  // namespace hf
