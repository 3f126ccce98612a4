#include "hfcore/point_layer.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "hfcore/coding/point_layer_decoder.h"
#include "hfcore/coding/point_layer_encoder.h"
#include "hfcore/geometry/mls.h"
#include "hfcore/geometry/neighbours.h"
#include "hfcore/metrics.h"
#include "hfcore/parallel.h"

namespace hf {

int LayerStepExponent(double lambda, const StreamHeader &stream) {
  if (!(lambda > 0)) return stream.height_min_exponent;
  const double e = std::floor(std::log2(8.0 / std::sqrt(lambda)));
  return static_cast<int>(std::max(-128.0, std::min(127.0, e)));
}

UncoveredPoints FindUncoveredPoints(const PointList &input, const PatchSet &patches,
                                    const PointList &resampled,
                                    const std::vector<uint32_t> &patch_of_point, int threads) {
  // Candidates: farther than a cell from the nearest patch point. Collected per block of
  // input points and joined in order: no per-input-point array stands beside the surface
  // below or the encoder's decoded points (17 bytes per input point were a grid-search
  // candidate's peak, dragon at 2 bpp).
  UncoveredPoints out;
  std::vector<UncoveredPoints::Point> &uncovered = out.points;
  // The decoded points' MLS surface below (its spacings made for the projections it serves),
  // whose k-d tree serves the nearest patch points too: one tree of them, not two.
  std::unique_ptr<MlsSurface> surface;
  if (resampled.size() >= 8) {
    MlsOptions mls = MetricsOptions().mls;
    mls.spacing_on_demand = true;  // for a few projections
    surface = std::make_unique<MlsSurface>(resampled, mls);
  }
  if (resampled.empty()) {
    for (size_t i = 0; i < input.size(); ++i)
      uncovered.push_back({static_cast<uint32_t>(i), 0.0, 0.0});
  } else {
    constexpr size_t kBlock = 4096;
    std::vector<std::vector<UncoveredPoints::Point>> blocks((input.size() + kBlock - 1) / kBlock);
    std::unique_ptr<KdTree3> own_tree;
    if (surface == nullptr) own_tree = std::make_unique<KdTree3>(resampled);
    const KdTree3 &tree = surface != nullptr ? surface->tree() : *own_tree;
    ParallelFor(blocks.size(), threads, [&](size_t b) {
      const size_t end = std::min(input.size(), (b + 1) * kBlock);
      for (size_t i = b * kBlock; i < end; ++i) {
        const Neighbour nb = tree.Nearest(input[i]);
        const double h = patches.patches[patch_of_point[nb.index]].frame.cell_size;
        if (nb.sq_dist > h * h) blocks[b].push_back({static_cast<uint32_t>(i), nb.sq_dist, h});
      }
    });
    for (const auto &block : blocks) uncovered.insert(uncovered.end(), block.begin(), block.end());
  }
  // What leaving a point out costs is its distance to the surface the decoded points define
  // (their MLS surface, as the metrics measure it), not to the nearest of them: across a gap
  // between cells, a tilted grid or a hole the surface spans anyway, that is much less. A
  // projection counts only where it lands among the decoded points (within two cells of one):
  // far from them the fit extrapolates a surface that nothing decodes to. A candidate within
  // a cell of that surface is carried by the patches after all.
  if (!uncovered.empty() && surface != nullptr) {
    const KdTree3 &tree = surface->tree();
    ParallelFor(uncovered.size(), threads, [&](size_t k) {
      const Vec3 &q = input[uncovered[k].index];
      const MlsProjection proj = surface->Project(q);
      if (!proj.ok) return;
      const Neighbour nb = tree.Nearest(proj.point);
      const double h = patches.patches[patch_of_point[nb.index]].frame.cell_size;
      if (nb.sq_dist > 4.0 * h * h) return;
      uncovered[k].sq_dist = std::min(uncovered[k].sq_dist, (proj.point - q).squaredNorm());
    });
    uncovered.erase(std::remove_if(uncovered.begin(), uncovered.end(),
                                   [&](const UncoveredPoints::Point &u) {
                                     return u.sq_dist <= u.cell * u.cell;
                                   }),
                    uncovered.end());
  }
  return out;
}

StatusOr<PointLayerChoice> ChoosePointLayer(const StreamHeader &stream, const PointList &input,
                                            const UncoveredPoints &uncovered_points,
                                            double lambda, size_t max_bytes, int step_offset) {
  PointLayerChoice choice;
  // Sorted below: a copy.
  std::vector<UncoveredPoints::Point> uncovered = uncovered_points.points;
  choice.uncovered = uncovered.size();
  BoundingBox box;
  for (const UncoveredPoints::Point &u : uncovered) {
    if (&u == &uncovered.front()) box.min = box.max = input[u.index];
    box.min = box.min.cwiseMin(input[u.index]);
    box.max = box.max.cwiseMax(input[u.index]);
  }
  PointList chosen;
  int step_exponent = 0;
  if (!uncovered.empty()) {
    // The cell side: by the price of a bit (point_layer.h), or the finest bit plane's for a
    // lossless cut; never finer than that plane (the heights stop there too), nor so fine
    // that the points lie more than 2^31 cells from the stream's corner, nor coarser than
    // that distance.
    const double extent = std::max((box.max - box.min).maxCoeff(), 1e-30);
    double reach = 1e-30;
    for (int a = 0; a < 3; ++a)
      reach = std::max({reach, std::abs(box.max[a] - static_cast<double>(stream.box_min[a])),
                        std::abs(box.min[a] - static_cast<double>(stream.box_min[a]))});
    step_exponent = std::max<int>(LayerStepExponent(lambda, stream) + step_offset,
                                  stream.height_min_exponent);
    const int reach_exponent = static_cast<int>(std::ceil(std::log2(reach)));
    step_exponent = std::max(reach_exponent - kMaxLayerAxisBits + 2,
                             std::min(reach_exponent + 1, step_exponent));
    step_exponent = std::max(-128, std::min(127, step_exponent));
    double step = std::ldexp(1.0, step_exponent);
    double quantization_sq = 0.25 * step * step;
    // Bits per point of a kd-tree over N points in C cells: about log2(C / N) + 2 per point
    // for spread points; measured and refined once.
    const double cells = std::pow(extent / step, 3.0);
    double bits_per_point =
        std::max(4.0, std::log2(std::max(2.0, cells / static_cast<double>(uncovered.size()))) + 2.0);
    // Most gain first, so that a cap keeps the points that matter most.
    std::stable_sort(uncovered.begin(), uncovered.end(),
                     [](const UncoveredPoints::Point &a, const UncoveredPoints::Point &b) {
                       return a.sq_dist > b.sq_dist;
                     });
    size_t keep = uncovered.size();
    // Over the cap, the cells first grow (up to two octaves, each about 3 bits less per
    // point): a point left out costs its whole distance, which for the points of small
    // patches dropped to the layer is far more than a coarser cell's error (autzen_lidar at
    // 4 bpp, 815 patches dropped: 7,117 of 17,877 points left out, E_rms 1.86 -> 6.1).
    constexpr int kMaxCoarsening = 2;
    int coarsened = 0;
    for (int round = 0; round < 6 + kMaxCoarsening; ++round) {
      chosen.clear();
      for (size_t k = 0; k < keep; ++k) {
        const UncoveredPoints::Point &u = uncovered[k];
        if (lambda <= 0 || lambda * (u.sq_dist - quantization_sq) > bits_per_point)
          chosen.push_back(input[u.index]);
      }
      if (chosen.empty()) break;
      HF_ASSIGN_OR_RETURN(choice.section, EncodePointLayer(stream, chosen, step_exponent));
      if (choice.section.size() > max_bytes) {
        if (coarsened < kMaxCoarsening && step_exponent < std::min(127, reach_exponent + 1)) {
          ++coarsened;
          ++step_exponent;
          step = std::ldexp(1.0, step_exponent);
          quantization_sq = 0.25 * step * step;
          bits_per_point = std::max(4.0, bits_per_point - 3.0);
          continue;
        }
        // Fewer points, in proportion (a little under, as sparser points cost more each).
        keep = static_cast<size_t>(0.9 * static_cast<double>(chosen.size()) *
                                   static_cast<double>(max_bytes) /
                                   static_cast<double>(choice.section.size()));
        if (keep == 0) {
          chosen.clear();
          break;
        }
        continue;
      }
      if (lambda <= 0 || round >= 1) break;
      bits_per_point = 8.0 * static_cast<double>(choice.section.size()) /
                       static_cast<double>(chosen.size());
    }
    if (choice.section.size() > max_bytes) chosen.clear();
  }
  if (chosen.empty()) {
    HF_ASSIGN_OR_RETURN(choice.section, EncodePointLayer(stream, chosen, 0));
  }
  choice.chosen = chosen.size();
  choice.step_exponent = step_exponent;
  size_t consumed = 0;
  HF_ASSIGN_OR_RETURN(choice.decoded,
                      DecodePointLayer(stream, choice.section.data(), choice.section.size(),
                                       &consumed));
  if (consumed != choice.section.size()) return InternalError("point layer: length mismatch");
  choice.bits_per_point = choice.decoded.empty()
                              ? 0.0
                              : 8.0 * static_cast<double>(choice.section.size()) /
                                    static_cast<double>(choice.decoded.size());
  return choice;
}

}  // namespace hf
