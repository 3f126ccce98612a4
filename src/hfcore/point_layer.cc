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

namespace {

// The second test of FindUncoveredPoints: a candidate within a cell of the decoded points'
// MLS surface (`surface`, of the resampled points) is carried after all.
void SpareCandidatesNearSurface(const PointList &input, const PatchSet &patches,
                                const MlsSurface &surface,
                                const std::vector<uint32_t> &patch_of_point, int threads,
                                std::vector<UncoveredPoints::Point> *uncovered) {
  // What leaving a point out costs is its distance to the surface the decoded points define
  // (their MLS surface, as the metrics measure it), not to the nearest of them: across a gap
  // between cells, a tilted grid or a hole the surface spans anyway, that is much less. A
  // projection counts only where it lands among the decoded points (within two cells of one):
  // far from them the fit extrapolates a surface that nothing decodes to. A candidate within
  // a cell of that surface is carried by the patches after all.
  if (uncovered->empty()) return;
  const KdTree3 &tree = surface.tree();
  ParallelFor(uncovered->size(), threads, [&](size_t k) {
    UncoveredPoints::Point &u = (*uncovered)[k];
    const Vec3 &q = input[u.index];
    const MlsProjection proj = surface.Project(q);
    if (!proj.ok) return;
    const Neighbour nb = tree.Nearest(proj.point);
    const double h = patches.patches[patch_of_point[nb.index]].frame.cell_size;
    if (nb.sq_dist > 4.0 * h * h) return;
    u.sq_dist = std::min(u.sq_dist, (proj.point - q).squaredNorm());
  });
  uncovered->erase(std::remove_if(uncovered->begin(), uncovered->end(),
                                  [&](const UncoveredPoints::Point &u) {
                                    return u.sq_dist <= u.cell * u.cell;
                                  }),
                   uncovered->end());
}

// The decoded points' MLS surface (its spacings made for the projections it serves), whose
// k-d tree serves the nearest patch points too: one tree of them, not two. Fewer than 8
// points have no surface, only a tree.
struct UncoveredSearch {
  std::unique_ptr<MlsSurface> surface;
  std::unique_ptr<KdTree3> own_tree;
  explicit UncoveredSearch(const PointList &resampled) {
    if (resampled.size() >= 8) {
      MlsOptions mls = MetricsOptions().mls;
      mls.spacing_on_demand = true;  // for a few projections
      surface = std::make_unique<MlsSurface>(resampled, mls);
    } else {
      own_tree = std::make_unique<KdTree3>(resampled);
    }
  }
  const KdTree3 &tree() const { return surface != nullptr ? surface->tree() : *own_tree; }
};

}  // namespace

UncoveredPoints FindUncoveredPoints(const PointList &input, const PatchSet &patches,
                                    const PointList &resampled,
                                    const std::vector<uint32_t> &patch_of_point, int threads,
                                    uint32_t track_patch_points) {
  // Candidates: farther than a cell from the nearest patch point. Collected per block of
  // input points and joined in order: no per-input-point array stands beside the surface
  // below or the encoder's decoded points (17 bytes per input point were a grid-search
  // candidate's peak, dragon at 2 bpp).
  UncoveredPoints out;
  out.tracked_patch_points = track_patch_points;
  std::vector<UncoveredPoints::Point> &uncovered = out.points;
  if (resampled.empty()) {
    for (size_t i = 0; i < input.size(); ++i)
      uncovered.push_back({static_cast<uint32_t>(i), 0.0, 0.0});
    return out;  // no patch to track
  }
  const UncoveredSearch search(resampled);
  const KdTree3 &tree = search.tree();
  constexpr size_t kBlock = 4096;
  const size_t block_count = (input.size() + kBlock - 1) / kBlock;
  std::vector<std::vector<UncoveredPoints::Point>> blocks(block_count);
  // The tracked lists' blocks in pages too (beside the surface, on the heap they would stay
  // resident as holes below it).
  std::vector<std::vector<UncoveredPoints::Tracked, PageAllocator<UncoveredPoints::Tracked>>>
      tracked(block_count);
  std::vector<std::vector<UncoveredPoints::Candidate, PageAllocator<UncoveredPoints::Candidate>>>
      candidates(block_count);
  ParallelFor(blocks.size(), threads, [&](size_t b) {
    const size_t end = std::min(input.size(), (b + 1) * kBlock);
    for (size_t i = b * kBlock; i < end; ++i) {
      const Neighbour nb = tree.Nearest(input[i]);
      const uint32_t patch = patch_of_point[nb.index];
      const double h = patches.patches[patch].frame.cell_size;
      const UncoveredPoints::Point point{static_cast<uint32_t>(i), nb.sq_dist, h};
      const bool candidate = nb.sq_dist > h * h;
      if (candidate) blocks[b].push_back(point);
      if (track_patch_points == 0) continue;
      if (candidate) candidates[b].push_back({point, patch});
      if (patches.patches[patch].source_points <= track_patch_points)
        tracked[b].push_back({point.index, patch});
    }
  });
  size_t tracked_count = 0, candidate_count = 0;
  for (size_t b = 0; b < block_count; ++b) {
    tracked_count += tracked[b].size();
    candidate_count += candidates[b].size();
  }
  out.near_tracked.reserve(tracked_count);
  out.candidates.reserve(candidate_count);
  for (size_t b = 0; b < block_count; ++b) {
    uncovered.insert(uncovered.end(), blocks[b].begin(), blocks[b].end());
    out.near_tracked.insert(out.near_tracked.end(), tracked[b].begin(), tracked[b].end());
    out.candidates.insert(out.candidates.end(), candidates[b].begin(), candidates[b].end());
  }
  if (search.surface != nullptr)
    SpareCandidatesNearSurface(input, patches, *search.surface, patch_of_point, threads,
                               &uncovered);
  return out;
}

StatusOr<UncoveredPoints> FindUncoveredPointsWithout(
    const PointList &input, const PatchSet &full, const UncoveredPoints &found,
    const std::vector<uint8_t> &drop, const PatchSet &patches, const PointList &resampled,
    const std::vector<uint32_t> &patch_of_point, int threads) {
  if (drop.size() != full.patches.size())
    return InternalError("FindUncoveredPointsWithout: one flag per patch needed");
  size_t kept = 0;
  for (size_t i = 0; i < drop.size(); ++i) {
    if (!drop[i]) {
      ++kept;
      continue;
    }
    if (full.patches[i].source_points > found.tracked_patch_points)
      return InternalError("FindUncoveredPointsWithout: a dropped patch was not tracked");
  }
  if (kept != patches.patches.size())
    return InternalError("FindUncoveredPointsWithout: the patches are not the kept ones");
  if (kept == 0 || resampled.empty())
    return FindUncoveredPoints(input, patches, resampled, patch_of_point, threads);
  // The first test: kept candidates stand as they were; the input points nearest to a
  // dropped patch (candidates or not) are searched again among the kept patches.
  std::vector<UncoveredPoints::Point> uncovered;
  std::vector<uint32_t> again;
  for (const UncoveredPoints::Candidate &c : found.candidates)
    if (!drop[c.patch]) uncovered.push_back(c.point);
  for (const UncoveredPoints::Tracked &t : found.near_tracked)
    if (drop[t.patch]) again.push_back(t.index);
  const UncoveredSearch search(resampled);
  std::vector<UncoveredPoints::Point> searched(again.size());
  ParallelFor(again.size(), threads, [&](size_t k) {
    const Neighbour nb = search.tree().Nearest(input[again[k]]);
    const double h = patches.patches[patch_of_point[nb.index]].frame.cell_size;
    searched[k] = {again[k], nb.sq_dist, h};
  });
  for (const UncoveredPoints::Point &s : searched)
    if (s.sq_dist > s.cell * s.cell) uncovered.push_back(s);
  // In input order, as the search of the subset gives them.
  std::sort(uncovered.begin(), uncovered.end(),
            [](const UncoveredPoints::Point &a, const UncoveredPoints::Point &b) {
              return a.index < b.index;
            });
  if (search.surface != nullptr)
    SpareCandidatesNearSurface(input, patches, *search.surface, patch_of_point, threads,
                               &uncovered);
  UncoveredPoints out;
  out.points = std::move(uncovered);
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
