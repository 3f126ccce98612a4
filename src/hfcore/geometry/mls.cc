#include "hfcore/geometry/mls.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "hfcore/parallel.h"

namespace hf {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

bool IsFinite(const Vec3 &v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// Value and derivatives of the local height polynomial
// f(u, v) = a0 + a1 u + a2 v + a3 u² + a4 uv + a5 v² (all in units of the kernel width h).
struct Height {
  double f, fu, fv, fuu, fuv, fvv;
};
Height EvaluateHeight(const Vec6 &a, double u, double v) {
  Height h;
  h.f = a[0] + a[1] * u + a[2] * v + a[3] * u * u + a[4] * u * v + a[5] * v * v;
  h.fu = a[1] + 2.0 * a[3] * u + a[4] * v;
  h.fv = a[2] + a[4] * u + 2.0 * a[5] * v;
  h.fuu = 2.0 * a[3];
  h.fuv = a[4];
  h.fvv = 2.0 * a[5];
  return h;
}

// Foot point of (uq, vq, zq) on the graph of f: minimises (u-uq)² + (v-vq)² + (f(u,v)-zq)²
// by Newton's method, falling back to Gauss-Newton where the Hessian is not positive definite
// (far on the concave side). The result is kept within `max_lateral` of (uc, vc), the fit
// centre, because the quadratic is only trusted near where it was fitted.
void FootPoint(const Vec6 &a, double uq, double vq, double zq, double uc, double vc,
               double max_lateral, double *u_out, double *v_out) {
  double u = uq, v = vq;
  for (int step = 0; step < 12; ++step) {
    const Height h = EvaluateHeight(a, u, v);
    const double r = h.f - zq;
    const double gu = (u - uq) + r * h.fu;
    const double gv = (v - vq) + r * h.fv;
    double huu = 1.0 + h.fu * h.fu + r * h.fuu;
    double huv = h.fu * h.fv + r * h.fuv;
    double hvv = 1.0 + h.fv * h.fv + r * h.fvv;
    double det = huu * hvv - huv * huv;
    if (!(huu > 0.0 && det > 1e-12)) {
      huu = 1.0 + h.fu * h.fu;
      huv = h.fu * h.fv;
      hvv = 1.0 + h.fv * h.fv;
      det = huu * hvv - huv * huv;  // >= 1
    }
    double du = -(hvv * gu - huv * gv) / det;
    double dv = -(huu * gv - huv * gu) / det;
    const double len = std::sqrt(du * du + dv * dv);
    if (len > 0.5) {  // damp: never jump far on one quadratic model
      du *= 0.5 / len;
      dv *= 0.5 / len;
    }
    u += du;
    v += dv;
    if (len < 1e-13) break;
  }
  const double lu = u - uc, lv = v - vc;
  const double lateral = std::sqrt(lu * lu + lv * lv);
  if (lateral > max_lateral) {
    u = uc + lu * (max_lateral / lateral);
    v = vc + lv * (max_lateral / lateral);
  }
  *u_out = u;
  *v_out = v;
}

// The raw spacing of a point from its nearest-first neighbour list: the mean distance to all
// but the first (the point itself, or a copy of it).
double MeanDistanceToOthers(const std::vector<Neighbour> &nb) {
  double sum = 0.0;
  for (size_t j = 1; j < nb.size(); ++j) sum += std::sqrt(nb[j].sq_dist);
  return nb.size() > 1 ? sum / static_cast<double>(nb.size() - 1) : 0.0;
}

}  // namespace

// A weighted quadratic height field over a weighted reference plane, fitted around a centre.
struct MlsSurface::LocalFit {
  Vec3 origin;        // weighted centroid of the neighbourhood
  Vec3 e1, e2, n;     // reference plane frame, n = plane normal
  double h = 0;       // kernel width used (after any widening)
  Vec6 coefficients;  // height polynomial, coordinates in units of h
};

// Per-thread scratch: Project() is called ~1e6 times per model, so no allocation per call
// once these have grown to the neighbourhood size.
struct MlsSurface::Scratch {
  std::vector<Neighbour> neighbours;
  std::vector<Neighbour> spacing_neighbours;
  std::vector<double> weights;
  std::vector<Vec3> offsets;  // a fit's (neighbour - origin) / h, for its two sums
  // Candidates of the last k-d tree query of the current Project() call (see GatherNeighbours).
  std::vector<Neighbour> candidates;
  Vec3 candidate_centre = Vec3::Zero();
  double candidate_radius = 0.0;     // distance of the farthest candidate from candidate_centre
  bool candidates_complete = false;  // the query returned the whole point set
  bool candidates_valid = false;
  uint64_t candidates_surface = 0;  // MlsSurface::id_ of the surface they belong to
};

namespace {
// Extra candidates fetched beyond the fit neighbourhood, so that the next iterate (which moves
// by a fraction of the spacing) can usually re-rank them instead of querying the tree again.
// Few: each makes every query and re-ranking dearer, and the next iterate mostly moves so
// little that four suffice (dragon at 2 bpp, 16 -> 4: 1.89 -> 1.98 M queries for 4.47 M fits,
// 5 % less encode time; the neighbours are exact either way).
constexpr size_t kExtraCandidates = 4;
}  // namespace

MlsSurface::Scratch &MlsSurface::ThreadScratch() {
  thread_local Scratch scratch;
  return scratch;
}

MlsSurface::MlsSurface(const PointList &points, const MlsOptions &options)
    : MlsSurface(points, options, TreeOnly{}) {
  MakeSpacings();
}

void MlsSurface::MakeSpacings() {
  if (options_.spacing_on_demand) return;  // made where a projection needs them (Spacing)
  ComputeAllSpacings();
}

MlsSurface::MlsSurface(const PointList &points, const MlsOptions &options, TreeOnly)
    : points_(points), options_(options), tree_(new KdTree3(points)) {
  static std::atomic<uint64_t> next_id{1};
  id_ = next_id.fetch_add(1);
  options_.spacing_neighbours = std::min(64, std::max(1, options_.spacing_neighbours));
  options_.min_neighbours = std::max(3, options_.min_neighbours);
  options_.fit_neighbours = std::max(options_.min_neighbours, options_.fit_neighbours);
  if (!(options_.max_kernel_growth >= 1.0)) options_.max_kernel_growth = 1.0;
  options_.max_iterations = std::max(1, options_.max_iterations);
  if (!(options_.kernel_scale > 0.0)) options_.kernel_scale = MlsOptions().kernel_scale;
  if (!(options_.support > 0.0)) options_.support = MlsOptions().support;
  if (!(options_.tolerance > 0.0)) options_.tolerance = MlsOptions().tolerance;
}

namespace {

// The smoothing of the raw spacings over a neighbourhood: the mean of its positive values (so
// that a cluster of duplicates does not drag its surroundings to zero), 0 if none is.
template <typename RawAt>
double PositiveMean(size_t count, RawAt raw_at) {
  double sum = 0.0;
  int used = 0;
  for (size_t j = 0; j < count; ++j) {
    const double s = raw_at(j);
    if (s > 0.0) {
      sum += s;
      ++used;
    }
  }
  return used > 0 ? sum / used : 0.0;
}

}  // namespace

void MlsSurface::ComputeAllSpacings() const {
  const size_t n = points_.size();
  const size_t k = static_cast<size_t>(options_.spacing_neighbours) + 1;  // + the point itself
  spacing_.assign(n, 0.0);
  if (n == 0) return;

  // Raw spacing: mean distance to the k-1 nearest others. The first neighbour is the point
  // itself (or a duplicate of it); both are at distance 0 and skipped. Every point has
  // min(k, n) neighbours.
  const size_t found = std::min(k, n);
  // In blocks of consecutive points, each with its neighbourhoods only: the block's raw
  // spacings, then those of its neighbours in later blocks not made yet (kept with their
  // neighbourhoods until their block comes: about a tenth of the points, across patch seams
  // and scan lines), then the block's smoothing. Keeping every neighbourhood cost 36 bytes
  // per point (dragon's decoded points: 7.8 MB at the encoder's peak, in the trials'
  // measures), finding them all again 9 % more encoder time.
  constexpr double kNotMade = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> raw(n, kNotMade);
  {
    constexpr size_t kBlock = size_t{1} << 16;
    std::vector<uint32_t> neighbourhoods;
    // Points of later blocks whose raw spacing is made: ascending, with their neighbourhoods.
    std::vector<uint32_t> early, early_neighbourhoods;
    std::vector<uint32_t> ahead, ahead_neighbourhoods;  // this block's additions to them
    // Point i's raw spacing, and its neighbourhood into `neighbourhood` (`found` entries).
    auto make_raw = [&](size_t i, uint32_t *neighbourhood, std::vector<Neighbour> *nb) {
      tree_->Knn(points_[i], k, nb);
      raw[i] = MeanDistanceToOthers(*nb);
      for (size_t j = 0; j < found; ++j) neighbourhood[j] = (*nb)[j].index;
    };
    for (size_t first = 0; first < n; first += kBlock) {
      const size_t last = std::min(n, first + kBlock);
      neighbourhoods.assign((last - first) * found, 0);
      ParallelForRange(last - first, options_.threads, 1024, [&](size_t begin, size_t end) {
        std::vector<Neighbour> nb;
        for (size_t b = begin; b < end; ++b) {
          const size_t i = first + b;
          const auto made = std::lower_bound(early.begin(), early.end(), static_cast<uint32_t>(i));
          if (made != early.end() && *made == i) {
            std::copy_n(early_neighbourhoods.begin() + (made - early.begin()) * found, found,
                        neighbourhoods.begin() + b * found);
            continue;
          }
          make_raw(i, neighbourhoods.data() + b * found, &nb);
        }
      });
      ahead.clear();
      for (uint32_t j : neighbourhoods)
        if (j >= last && std::isnan(raw[j])) ahead.push_back(j);
      std::sort(ahead.begin(), ahead.end());
      ahead.erase(std::unique(ahead.begin(), ahead.end()), ahead.end());
      ahead_neighbourhoods.assign(ahead.size() * found, 0);
      ParallelForRange(ahead.size(), options_.threads, 256, [&](size_t begin, size_t end) {
        std::vector<Neighbour> nb;
        for (size_t a = begin; a < end; ++a)
          make_raw(ahead[a], ahead_neighbourhoods.data() + a * found, &nb);
      });
      // One smoothing pass over the same neighbourhoods.
      ParallelFor(last - first, options_.threads, [&](size_t b) {
        spacing_[first + b] =
            PositiveMean(found, [&](size_t j) { return raw[neighbourhoods[b * found + j]]; });
      });
      // The early points still to come, merged with this block's (the two sets are apart).
      std::vector<uint32_t> merged, merged_neighbourhoods;
      merged.reserve(early.size() + ahead.size());
      merged_neighbourhoods.reserve((early.size() + ahead.size()) * found);
      size_t e = std::lower_bound(early.begin(), early.end(), static_cast<uint32_t>(last)) -
                 early.begin();
      size_t a = 0;
      while (e < early.size() || a < ahead.size()) {
        const bool from_early = a == ahead.size() || (e < early.size() && early[e] < ahead[a]);
        const std::vector<uint32_t> &ids = from_early ? early : ahead;
        const std::vector<uint32_t> &lists = from_early ? early_neighbourhoods : ahead_neighbourhoods;
        const size_t at = from_early ? e++ : a++;
        merged.push_back(ids[at]);
        merged_neighbourhoods.insert(merged_neighbourhoods.end(), lists.begin() + at * found,
                                     lists.begin() + (at + 1) * found);
      }
      early.swap(merged);
      early_neighbourhoods.swap(merged_neighbourhoods);
    }
  }
  // The median of the positive spacings, sorted in raw's place: the trials build surfaces at
  // the encoder's peak, so no buffer more than needed.
  size_t positive = 0;
  for (double s : spacing_) {
    if (s > 0.0) raw[positive++] = s;
  }
  if (positive == 0) return;  // all points coincide: every projection fails
  std::nth_element(raw.begin(), raw.begin() + positive / 2, raw.begin() + positive);
  median_spacing_ = raw[positive / 2];
  for (double &s : spacing_) {
    if (!(s > 0.0)) s = median_spacing_;
  }
}

// Point i's raw spacing: the mean distance to its k - 1 nearest others, as ComputeAllSpacings.
double MlsSurface::RawSpacing(size_t i, std::vector<Neighbour> *nb) const {
  double raw = 0.0;
  if (FindMade(raw_on_demand_, i, &raw)) return raw;
  tree_->Knn(points_[i], static_cast<size_t>(options_.spacing_neighbours) + 1, nb);
  raw = MeanDistanceToOthers(*nb);
  Remember(&raw_on_demand_, i, raw);
  return raw;
}

bool MlsSurface::FindMade(const std::unordered_map<uint32_t, double> &made, size_t i,
                          double *value) const {
  std::lock_guard<std::mutex> lock(on_demand_mutex_);
  const auto found = made.find(static_cast<uint32_t>(i));
  if (found == made.end()) return false;
  *value = found->second;
  return true;
}

void MlsSurface::Remember(std::unordered_map<uint32_t, double> *made, size_t i,
                          double value) const {
  std::lock_guard<std::mutex> lock(on_demand_mutex_);
  made->emplace(static_cast<uint32_t>(i), value);  // racing threads made the same value
}

double MlsSurface::Spacing(size_t i) const {
  if (!options_.spacing_on_demand || all_spacings_.load(std::memory_order_acquire))
    return spacing_[i];
  double known = 0.0;
  if (FindMade(spacing_on_demand_, i, &known)) return known;
  // The smoothing of ComputeAllSpacings over point i's neighbourhood; the raw spacings of its
  // members from their own neighbourhoods (a buffer apart from the callers').
  thread_local std::vector<Neighbour> own, member;
  tree_->Knn(points_[i], static_cast<size_t>(options_.spacing_neighbours) + 1, &own);
  const double spacing =
      PositiveMean(own.size(), [&](size_t j) { return RawSpacing(own[j].index, &member); });
  if (spacing > 0.0) {
    Remember(&spacing_on_demand_, i, spacing);
    return spacing;
  }
  // No spacing of its own: the median of all stands in, which needs them all.
  EnsureAllSpacings();
  return spacing_[i];
}

void MlsSurface::EnsureAllSpacings() const {
  if (!options_.spacing_on_demand || all_spacings_.load(std::memory_order_acquire)) return;
  std::call_once(all_once_, [this] {
    ComputeAllSpacings();
    all_spacings_.store(true, std::memory_order_release);
  });
}

double MlsSurface::median_spacing() const {
  EnsureAllSpacings();
  return median_spacing_;
}

MlsSurface::~MlsSurface() = default;

double MlsSurface::InterpolateSpacing(const std::vector<Neighbour> &nb, size_t count) const {
  count = std::min(count, nb.size());
  if (count == 0) return median_spacing();
  if (count == 1) return Spacing(nb[0].index);
  // Weights (1 - d²/d_last²)² vanish at the farthest neighbour used, so the interpolant is
  // continuous in the query position even where the neighbour set changes.
  const double last = nb[count - 1].sq_dist;
  double sum = 0.0, weight_sum = 0.0;
  if (last > 0.0) {
    for (size_t j = 0; j + 1 < count; ++j) {
      const double t = 1.0 - nb[j].sq_dist / last;
      const double w = t * t;
      sum += w * Spacing(nb[j].index);
      weight_sum += w;
    }
  }
  if (!(weight_sum > 0.0)) {
    for (size_t j = 0; j < count; ++j) sum += Spacing(nb[j].index);
    return sum / static_cast<double>(count);
  }
  return sum / weight_sum;
}

double MlsSurface::SpacingAt(const Vec3 &q) const {
  if (points_.empty() || !IsFinite(q)) return median_spacing();
  std::vector<Neighbour> &nb = ThreadScratch().spacing_neighbours;
  const size_t count = static_cast<size_t>(options_.spacing_neighbours) + 1;
  tree_->Knn(q, count, &nb);
  return InterpolateSpacing(nb, count);
}

void MlsSurface::GatherNeighbours(const Vec3 &centre, size_t wanted, Scratch *scratch) const {
  std::vector<Neighbour> &nb = scratch->neighbours;
  std::vector<Neighbour> &candidates = scratch->candidates;
  if (scratch->candidates_valid) {
    // Every point outside the candidate set is at least candidate_radius from the old centre,
    // hence at least candidate_radius - delta from the new one: if the wanted-th nearest
    // candidate is closer than that, the candidates hold the exact `wanted` nearest points.
    const double delta = (centre - scratch->candidate_centre).norm();
    nb.resize(candidates.size());
    for (size_t j = 0; j < candidates.size(); ++j) {
      const uint32_t index = candidates[j].index;
      nb[j] = Neighbour{index, (points_[index] - centre).squaredNorm()};
    }
    // The candidates are nearest first from the old centre, so nearly in order from the new:
    // an insertion sort (the same order as any sort, the index breaking ties).
    const auto before = [](const Neighbour &a, const Neighbour &b) {
      return a.sq_dist < b.sq_dist || (a.sq_dist == b.sq_dist && a.index < b.index);
    };
    for (size_t j = 1; j < nb.size(); ++j) {
      const Neighbour moving = nb[j];
      size_t k = j;
      for (; k > 0 && before(moving, nb[k - 1]); --k) nb[k] = nb[k - 1];
      nb[k] = moving;
    }
    if (nb.size() > wanted) nb.resize(wanted);
    if (scratch->candidates_complete ||
        (nb.size() == wanted &&
         std::sqrt(nb.back().sq_dist) + delta <= scratch->candidate_radius)) {
      return;
    }
  }
  tree_->Knn(centre, wanted + kExtraCandidates, &candidates);
  scratch->candidate_centre = centre;
  scratch->candidate_radius = candidates.empty() ? 0.0 : std::sqrt(candidates.back().sq_dist);
  scratch->candidates_complete = candidates.size() < wanted + kExtraCandidates;
  scratch->candidates_valid = true;
  scratch->candidates_surface = id_;
  nb.assign(candidates.begin(),
            candidates.begin() + static_cast<std::ptrdiff_t>(std::min(wanted, candidates.size())));
}

bool MlsSurface::FitAt(const Vec3 &centre, LocalFit *fit, Neighbour *nearest) const {
  Scratch &scratch = ThreadScratch();
  std::vector<Neighbour> &nb = scratch.neighbours;
  std::vector<double> &w = scratch.weights;

  // One k-d tree query serves the nearest sample, the kernel width and the fit.
  const size_t spacing_count = static_cast<size_t>(options_.spacing_neighbours) + 1;
  const size_t min_count = static_cast<size_t>(options_.min_neighbours);
  const size_t wanted =
      std::max(static_cast<size_t>(options_.fit_neighbours), std::max(spacing_count, min_count));
  GatherNeighbours(centre, wanted, &scratch);
  if (nb.empty()) return false;
  *nearest = nb[0];
  if (nb.size() < min_count) return false;
  const double nominal_h = options_.kernel_scale * InterpolateSpacing(nb, spacing_count);
  if (!(nominal_h > 0.0) || !std::isfinite(nominal_h)) return false;
  // Sparse neighbourhood: widen the kernel until min_neighbours lie within half the support,
  // up to max_kernel_growth; beyond that the neighbours are not a local surface sample.
  const double support = options_.support;
  double h = std::max(nominal_h, 2.0 * std::sqrt(nb[min_count - 1].sq_dist) / support);
  if (h > options_.max_kernel_growth * nominal_h) return false;
  // The kernel ends at support * h, or at the farthest neighbour found if that is nearer; the
  // weights are shifted to vanish there, so they stay continuous as the centre moves.
  double cutoff_sq = support * support * h * h;
  if (nb.size() == wanted) cutoff_sq = std::min(cutoff_sq, nb.back().sq_dist);
  const double inv_h2 = 1.0 / (h * h);
  const double cutoff = std::exp(-cutoff_sq * inv_h2);

  // Weighted centroid, relative to the centre for precision.
  w.resize(nb.size());
  double weight_sum = 0.0;
  Vec3 mean = Vec3::Zero();
  for (size_t j = 0; j < nb.size(); ++j) {
    const double wj = nb[j].sq_dist < cutoff_sq ? std::exp(-nb[j].sq_dist * inv_h2) - cutoff : 0.0;
    w[j] = wj > 0.0 ? wj : 0.0;
    if (w[j] == 0.0) continue;
    weight_sum += w[j];
    mean += w[j] * (points_[nb[j].index] - centre);
  }
  if (!(weight_sum > 0.0)) return false;
  mean /= weight_sum;
  const Vec3 origin = centre + mean;

  // Weighted covariance (scaled by 1/h so that the eigen solver sees O(1) numbers).
  // Only the lower triangles of this matrix and of the normal matrix below are summed: the
  // solvers read no more.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  std::vector<Vec3> &offsets = scratch.offsets;
  offsets.resize(nb.size());
  for (size_t j = 0; j < nb.size(); ++j) {
    if (w[j] == 0.0) continue;
    offsets[j] = (points_[nb[j].index] - origin) / h;
    AddWeightedOuterLower(w[j], offsets[j], &cov);
  }
  cov /= weight_sum;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(cov);
  const Vec3 eval = solver.eigenvalues();
  // Collinear (or coincident) neighbourhood: no plane is defined.
  if (!(eval[2] > 0.0) || !(eval[1] > 1e-8 * eval[2])) return false;
  Vec3 n = solver.eigenvectors().col(0);
  Vec3 e1 = solver.eigenvectors().col(2);
  if (!IsFinite(n) || !IsFinite(e1) || !(n.norm() > 0.5) || !(e1.norm() > 0.5)) return false;
  n.normalize();
  e1 = (e1 - e1.dot(n) * n).normalized();
  const Vec3 e2 = n.cross(e1);

  // Weighted least-squares quadratic height over the plane. The tiny ridge keeps the system
  // solvable when the neighbours cannot determine every curvature term (e.g. a conic
  // arrangement); its bias is ~1e-9 relative, far below anything we measure.
  // The sums are kept in plain locals, not in the matrix: entry-by-entry updates of a 6 x 6
  // on the stack made the compiler's paired loads wait on single stores (about a third of a
  // fit's own time). The same products summed in the same order.
  double lower[21] = {};  // the lower triangle, row by row
  double moments[6] = {};
  for (size_t j = 0; j < nb.size(); ++j) {
    if (w[j] == 0.0) continue;
    const Vec3 &d = offsets[j];
    const double u = d.dot(e1), v = d.dot(e2), z = d.dot(n);
    const double phi[6] = {1.0, u, v, u * u, u * v, v * v};
    int entry = 0;
    for (int r = 0; r < 6; ++r) {
      const double wr = w[j] * phi[r];
      for (int c = 0; c <= r; ++c) lower[entry++] += wr * phi[c];
    }
    const double wz = w[j] * z;
    for (int r = 0; r < 6; ++r) moments[r] += wz * phi[r];
  }
  Mat6 normal_matrix = Mat6::Zero();
  Vec6 rhs;
  for (int r = 0, entry = 0; r < 6; ++r) {
    rhs[r] = moments[r];
    for (int c = 0; c <= r; ++c) normal_matrix(r, c) = lower[entry++];
  }
  for (int i = 1; i < 6; ++i) normal_matrix(i, i) += 1e-9 * weight_sum;
  const Eigen::LLT<Mat6> llt(normal_matrix);
  if (llt.info() != Eigen::Success) return false;
  const Vec6 coefficients = llt.solve(rhs);
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(coefficients[i])) return false;
  }

  fit->origin = origin;
  fit->e1 = e1;
  fit->e2 = e2;
  fit->n = n;
  fit->h = h;
  fit->coefficients = coefficients;
  return true;
}

MlsProjection MlsSurface::Project(const Vec3 &q, bool continue_previous) const {
  MlsProjection out;
  out.point = q;
  // The median is positive exactly when some point's spacing is (then every point's is): point
  // 0's tells, without all of them for a surface that makes its spacings on demand.
  if (points_.empty() || !(Spacing(0) > 0.0) || !IsFinite(q)) return out;

  // Fixed-point iteration x <- F(x) = foot point of q on the quadratic fitted around x. Where
  // the fit depends strongly on its centre (near boundaries, thin parts, sparse or noisy
  // regions) F contracts only linearly, by a steady ratio along a steady line (or oscillates
  // across it); then the step is extrapolated to the limit of that geometric series
  // (Aitken-like). Every iterate is re-fitted, so this changes the speed, not the fixed point.
  // Candidates are reused within one call, and from the previous call where asked.
  Scratch &scratch = ThreadScratch();
  if (!continue_previous || scratch.candidates_surface != id_) scratch.candidates_valid = false;
  Vec3 x = q;
  LocalFit fit;
  Neighbour nearest{0, 0.0};
  Vec3 previous_step = Vec3::Zero();
  bool have_previous_step = false;
  double last_step_length = 0.0, last_h = 0.0;
  Vec3 last_start = q;
  // Thin parts (two sheets within a kernel width) can make the map oscillate with a slope
  // below -1, so that plain iteration never settles; a damped step x + w (F(x) - x) with a
  // smaller w then converges to the same fixed point.
  double damping = 1.0;
  for (int iteration = 1; iteration <= options_.max_iterations; ++iteration) {
    const bool fitted = FitAt(x, &fit, &nearest);
    if (iteration == 1) {
      // Start at q when it is near the samples, else at its nearest sample: a kernel centred
      // far from every sample sees only a meaningless far-field average (or nothing).
      const double start_radius =
          0.5 * options_.support * options_.kernel_scale * Spacing(nearest.index);
      if (nearest.sq_dist > start_radius * start_radius) {
        x = points_[nearest.index];
        if (!FitAt(x, &fit, &nearest)) return out;
      } else if (!fitted) {
        return out;
      }
    } else if (!fitted) {
      return out;
    }
    const Vec3 ql = (q - fit.origin) / fit.h;
    const Vec3 xl = (x - fit.origin) / fit.h;
    double u = 0.0, v = 0.0;
    FootPoint(fit.coefficients, ql.dot(fit.e1), ql.dot(fit.e2), ql.dot(fit.n), xl.dot(fit.e1),
              xl.dot(fit.e2), /*max_lateral=*/1.0, &u, &v);
    const Height height = EvaluateHeight(fit.coefficients, u, v);
    const Vec3 next = fit.origin + fit.h * (u * fit.e1 + v * fit.e2 + height.f * fit.n);
    const Vec3 normal = (fit.n - height.fu * fit.e1 - height.fv * fit.e2).normalized();
    if (!IsFinite(next) || !IsFinite(normal)) return out;
    const Vec3 step = next - x;
    const double step_length = step.norm();
    out.point = next;
    out.normal = normal;
    out.iterations = iteration;
    const double tolerance = options_.tolerance * fit.h;
    if (step_length <= tolerance) {
      out.ok = true;
      break;
    }
    last_step_length = step_length;
    last_h = fit.h;
    last_start = x;
    x += damping * step;
    if (have_previous_step) {
      const double previous_length = previous_step.norm();
      const double ratio = step_length / previous_length;
      // Fast contraction: the steps still to come sum to about step * ratio / (1 - ratio), so
      // `next` is already within tolerance of the fixed point (saves a confirming iteration).
      if (ratio < 0.5 && step_length * ratio / (1.0 - ratio) <= tolerance) {
        out.ok = true;
        break;
      }
      // Steps along a steady line shrinking by a steady factor: jump to the limit of the
      // series, x + step * rho / (1 - rho), rho < 0 when the iteration oscillates.
      const double cosine = step.dot(previous_step) / (step_length * previous_length);
      if (std::abs(cosine) > 0.95 && ratio > 0.1 && ratio < 0.95) {
        const double rho = cosine > 0.0 ? ratio : -ratio;
        // At most 4 more steps and a quarter kernel width: a wrong guess costs one iteration.
        const double extra = std::min(std::min(rho / (1.0 - rho), 4.0), 0.25 * fit.h / step_length);
        x += extra * step;
        have_previous_step = false;  // the next step starts a new series
        continue;
      }
      // Oscillation that does not shrink: damp more and redo this step.
      if (cosine < -0.5 && ratio >= 0.8 && damping > 1.0 / 16) {
        damping *= 0.5;
        x = last_start + damping * step;
        have_previous_step = false;
        continue;
      }
    }
    previous_step = step;
    have_previous_step = true;
  }
  if (!out.ok && out.iterations == options_.max_iterations &&
      last_step_length <= options_.loose_tolerance * last_h) {
    out.point = 0.5 * (last_start + out.point);
    out.ok = true;
  }
  return out;
}

}  // namespace hf
