// Moving-least-squares (MLS) surface of a point set and its projection operator.
// Used by the error metric (hfdraco_metrics) and by the encoder's resampling stage.
// The variant and its parameters are documented in docs/metrics.md.
//
// Variant: at a centre x, a Gaussian-weighted reference plane (weighted centroid + weighted
// PCA), then a weighted quadratic height fit z = f(u, v) over that plane. The surface is the
// set of points x lying on their own local quadratic. Project(q) iterates: fit at x, move x to
// the orthogonal foot point of q on the fitted quadratic, repeat until x stops moving. A
// plane-only fit would be biased by ~h²/(2R) on curved surfaces; the quadratic removes that
// term (what remains is ~h⁴/(4R³) on a sphere of radius R, kernel width h).
#ifndef HFCORE_GEOMETRY_MLS_H_
#define HFCORE_GEOMETRY_MLS_H_

#include <atomic>
#include <limits>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "hfcore/geometry/neighbours.h"
#include "hfcore/types.h"

namespace hf {

struct MlsOptions {
  // Local sample spacing at a point = mean distance to its `spacing_neighbours` nearest other
  // points (then averaged once over the same neighbourhood to smooth it). Between samples it is
  // interpolated from the `spacing_neighbours` nearest points with weights that vanish at the
  // next neighbour, so the kernel width varies continuously over space.
  int spacing_neighbours = 8;
  // Kernel: w(d) = exp(-d²/h²) - exp(-r²/h²) for d < r, 0 beyond (continuous), with
  // h = kernel_scale * (local spacing at the fit centre) and r = support * h, or the distance
  // of the farthest of the `fit_neighbours` nearest points if that is smaller.
  double kernel_scale = 1.5;
  double support = 2.0;
  int fit_neighbours = 32;
  // Where fewer than `min_neighbours` points lie within half the support, h grows until they
  // do; if that needs more than max_kernel_growth * h the projection fails (ok = false).
  int min_neighbours = 8;
  double max_kernel_growth = 4.0;
  // The projection iteration stops when x moves less than tolerance * h (or when the steps
  // still to come, estimated from the contraction ratio, sum to less than that); after
  // max_iterations it gives up (ok = false; point/normal still hold the last iterate).
  int max_iterations = 16;
  double tolerance = 1e-6;
  // If the iteration has not met `tolerance` after max_iterations but its last step is below
  // loose_tolerance * h, it is accepted (ok = true) at the midpoint of the last two iterates:
  // near sharp tips and thin parts the fixed-point map can keep oscillating by a tiny amount,
  // and such a point is far better than no projection.
  double loose_tolerance = 1e-3;
  int threads = 0;  // for the precomputation in the constructor; <= 0 = all cores
  // The per-point spacings are made where projections need them, not all in the constructor:
  // the same surface, for one that serves a few projections (the encoder's uncovered points:
  // a few hundred on a surface of 200 k points). All are made at once where a point has no
  // spacing of its own (its median then stands in) or median_spacing() is asked.
  bool spacing_on_demand = false;
};

// Whether surfaces of the same points made with `a` and with `b` are the same surface (every
// option but `threads` and `spacing_on_demand`, which do not change the result).
inline bool SameMlsSurface(const MlsOptions &a, const MlsOptions &b) {
  static_assert(sizeof(MlsOptions) == 72, "a new MlsOptions field: compare it here");
  return a.spacing_neighbours == b.spacing_neighbours && a.kernel_scale == b.kernel_scale &&
         a.support == b.support && a.fit_neighbours == b.fit_neighbours &&
         a.min_neighbours == b.min_neighbours && a.max_kernel_growth == b.max_kernel_growth &&
         a.max_iterations == b.max_iterations && a.tolerance == b.tolerance &&
         a.loose_tolerance == b.loose_tolerance;
}

struct MlsProjection {
  Vec3 point = Vec3::Zero();   // the projection P(q) on the MLS surface
  Vec3 normal = Vec3::Zero();  // unit surface normal at `point` (sign arbitrary)
  int iterations = 0;
  bool ok = false;  // false if there were too few neighbours / the fit failed
};

// The MLS surface S(P) of a point set. Construction builds a k-d tree and the per-point
// local spacing; Project() is const and safe to call from many threads.
class MlsSurface {
 public:
  // `points` must outlive the surface and must not change. Non-finite coordinates are the
  // caller's responsibility (hf::ComputeGeometryErrors rejects them).
  explicit MlsSurface(const PointList &points, const MlsOptions &options = MlsOptions());
  // The k-d tree only: the spacings are made by MakeSpacings(), which must return before any
  // call but points(), tree() and options(). So the encoder's analysis makes them beside its
  // neighbour graph and normal orientation, which need only the tree.
  struct TreeOnly {};
  MlsSurface(const PointList &points, const MlsOptions &options, TreeOnly);
  void MakeSpacings();
  ~MlsSurface();
  MlsSurface(const MlsSurface &) = delete;
  MlsSurface &operator=(const MlsSurface &) = delete;

  // Orthogonal projection of q onto the MLS surface (Newton-like fixed point iteration).
  // Never returns NaN: on failure `point` is q (or the last finite iterate) and ok = false.
  // `continue_previous`: q is near the previous Project() call's on this thread and surface
  // (e.g. the next step of one grid cell's line search), whose k-d tree candidates may then
  // serve this call's fits. The neighbours are the exact nearest either way; callers keep the
  // sequence of calls independent of the thread count, as ties may be broken differently.
  MlsProjection Project(const Vec3 &q, bool continue_previous = false) const;

  const PointList &points() const { return points_; }
  const KdTree3 &tree() const { return *tree_; }
  const MlsOptions &options() const { return options_; }
  // Local sample spacing of point i, and interpolated at an arbitrary position.
  // 0 only if every point of the set is at the same position.
  double spacing(size_t i) const { return Spacing(i); }
  double SpacingAt(const Vec3 &q) const;
  // Median of the per-point spacings (a global scale for the set).
  double median_spacing() const;

 private:
  struct LocalFit;
  struct Scratch;  // per-thread buffers, so that Project() does not allocate
  static Scratch &ThreadScratch();
  // The `wanted` nearest points of `centre`, nearest first, into scratch->neighbours.
  void GatherNeighbours(const Vec3 &centre, size_t wanted, Scratch *scratch) const;
  // Spacing interpolated from the first `count` entries of a nearest-first neighbour list.
  double InterpolateSpacing(const std::vector<Neighbour> &nb, size_t count) const;
  // Fits the local quadratic around `centre`; `nearest` receives centre's nearest sample
  // (also when the fit fails, if the set is not empty).
  bool FitAt(const Vec3 &centre, LocalFit *fit, Neighbour *nearest) const;

  // Every point's spacing and their median (the constructor's precomputation).
  void ComputeAllSpacings() const;
  void EnsureAllSpacings() const;  // spacing_on_demand: ComputeAllSpacings, once
  double Spacing(size_t i) const;
  double RawSpacing(size_t i, std::vector<Neighbour> *buffer) const;  // spacing_on_demand

  const PointList &points_;
  MlsOptions options_;
  std::unique_ptr<KdTree3> tree_;
  // Made in the constructor, or by ComputeAllSpacings on demand (then all_spacings_ is set).
  mutable std::vector<double> spacing_;
  mutable double median_spacing_ = 0.0;
  // spacing_on_demand: the values made so far, by point, and whether all are made. Maps, not
  // arrays of the set's size: such a surface serves a few hundred projections over 10^5
  // points or more (16 bytes per point at the encoder's peak, dragon at 2 bpp).
  bool FindMade(const std::unordered_map<uint32_t, double> &made, size_t i, double *value) const;
  void Remember(std::unordered_map<uint32_t, double> *made, size_t i, double value) const;
  mutable std::mutex on_demand_mutex_;
  mutable std::unordered_map<uint32_t, double> raw_on_demand_, spacing_on_demand_;
  mutable std::once_flag all_once_;
  mutable std::atomic<bool> all_spacings_{false};
  uint64_t id_ = 0;  // unique per surface: whose candidates a thread's scratch holds
};

}  // namespace hf

#endif  // HFCORE_GEOMETRY_MLS_H_
