#include "hfcore/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "hfcore/geometry/neighbours.h"
#include "hfcore/geometry/normals.h"
#include "hfcore/parallel.h"

namespace hf {
namespace {

constexpr size_t kGrain = 512;

Status ValidatePoints(const PointList &points, const std::string &name) {
  if (points.empty()) return InvalidArgument(name + " point set is empty");
  for (size_t i = 0; i < points.size(); ++i) {
    const Vec3 &p = points[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      return InvalidArgument(name + " point " + std::to_string(i) + " has a non-finite coordinate");
    }
  }
  return Status::Ok();
}

Status ValidateNormals(const PointList *normals, size_t count, const std::string &name) {
  if (normals == nullptr) return Status::Ok();
  if (normals->size() != count) {
    return InvalidArgument(name + " normals: " + std::to_string(normals->size()) + " given for " +
                           std::to_string(count) + " points");
  }
  for (size_t i = 0; i < normals->size(); ++i) {
    const Vec3 &n = (*normals)[i];
    if (!std::isfinite(n[0]) || !std::isfinite(n[1]) || !std::isfinite(n[2])) {
      return InvalidArgument(name + " normal " + std::to_string(i) +
                             " has a non-finite coordinate");
    }
  }
  return Status::Ok();
}

double Psnr(double peak, double rms) {
  if (!(rms > 0.0)) return std::numeric_limits<double>::infinity();
  return 20.0 * std::log10(peak / rms);
}

// Unit normals of a target set: the given ones normalised (zero stays zero, which makes D2
// fall back to D1 for that point), or PCA estimates.
PointList TargetNormals(const PointList &points, const PointList *given, const KdTree3 &tree, int k,
                        int threads) {
  if (given == nullptr) return EstimateUnorientedNormals(points, tree, std::max(3, k), threads);
  PointList normals(given->size());
  for (size_t i = 0; i < given->size(); ++i) {
    const double len = (*given)[i].norm();
    normals[i] = len > 0.0 ? Vec3((*given)[i] / len) : Vec3(Vec3::Zero());
  }
  return normals;
}

struct Direction {
  double d1_mse = 0, d2_mse = 0, hausdorff = 0;
};

// Point-to-point and point-to-plane errors of every point of `from` against its nearest point
// in `to` (whose tree and normals are given).
Direction MeasureNearest(const PointList &from, const PointList &to, const KdTree3 &to_tree,
                         const PointList &to_normals, int threads) {
  std::vector<double> sq_point(from.size()), sq_plane(from.size());
  ParallelForRange(from.size(), threads, kGrain, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const Neighbour nn = to_tree.Nearest(from[i]);
      const Vec3 error = from[i] - to[nn.index];
      const Vec3 &normal = to_normals[nn.index];
      sq_point[i] = error.squaredNorm();
      const double along = error.dot(normal);
      sq_plane[i] = normal.squaredNorm() > 0.0 ? along * along : sq_point[i];
    }
  });
  // Summed in index order: the result does not depend on the thread count.
  Direction d;
  double max_sq = 0.0;
  for (size_t i = 0; i < from.size(); ++i) {
    d.d1_mse += sq_point[i];
    d.d2_mse += sq_plane[i];
    max_sq = std::max(max_sq, sq_point[i]);
  }
  d.d1_mse /= static_cast<double>(from.size());
  d.d2_mse /= static_cast<double>(from.size());
  d.hausdorff = std::sqrt(max_sq);
  return d;
}

}  // namespace

SurfaceSampleSet SampleSurface(const MlsSurface &from, MlsSampling sampling, int threads,
                               size_t max_samples) {
  SurfaceSampleSet set;
  const PointList &points = from.points();
  if (points.empty()) return set;
  const size_t stride =
      max_samples == 0 ? 1 : std::max<size_t>(1, (points.size() + max_samples - 1) / max_samples);
  const size_t samples = (points.size() + stride - 1) / stride;
  set.samples.resize(samples);
  set.own_failed.assign(samples, 0);
  ParallelForRange(samples, threads, kGrain, [&](size_t begin, size_t end) {
    for (size_t s = begin; s < end; ++s) {
      const Vec3 &p = points[s * stride];
      set.samples[s] = p;
      if (sampling == MlsSampling::kSurfaceSamples) {
        const MlsProjection own = from.Project(p);
        if (own.ok) {
          set.samples[s] = own.point;
        } else {
          set.own_failed[s] = 1;  // the raw point stands in for the sample
        }
      }
    }
  });
  return set;
}

double RmsSampleDistance(const SurfaceSampleSet &from, const MlsSurface &to, int threads,
                         size_t *failures) {
  if (failures) *failures = 0;
  const PointList &targets = to.points();
  const size_t samples = from.samples.size();
  if (samples == 0 || targets.empty()) return 0.0;
  std::vector<double> sq(samples);
  std::vector<uint8_t> failed(samples, 0);
  ParallelForRange(samples, threads, kGrain, [&](size_t begin, size_t end) {
    for (size_t s = begin; s < end; ++s) {
      const Vec3 &sample = from.samples[s];
      bool ok = !from.own_failed[s];
      const MlsProjection projection = to.Project(sample);
      if (projection.ok) {
        sq[s] = (sample - projection.point).squaredNorm();
      } else if (projection.iterations > 0) {
        // The iteration did not settle (thin parts, sharp tips, degenerate clouds such as
        // coarsely quantized ones). Its last iterate is the foot point on a local quadratic
        // fit, usually much closer than the nearest sample (which adds the spacing), but it
        // may also have wandered off: take the smaller of the two.
        ok = false;
        sq[s] = std::min((sample - projection.point).squaredNorm(),
                         (sample - targets[to.tree().Nearest(sample).index]).squaredNorm());
      } else {
        ok = false;
        sq[s] = (sample - targets[to.tree().Nearest(sample).index]).squaredNorm();
      }
      failed[s] = ok ? 0 : 1;
    }
  });
  // Summed in index order: the result does not depend on the thread count.
  double sum = 0.0;
  size_t failed_count = 0;
  for (size_t s = 0; s < samples; ++s) {
    sum += sq[s];
    failed_count += failed[s];
  }
  if (failures) *failures = failed_count;
  return std::sqrt(sum / static_cast<double>(samples));
}

double RmsSurfaceDistance(const MlsSurface &from, const MlsSurface &to, MlsSampling sampling,
                          int threads, size_t *failures, size_t max_samples) {
  if (failures) *failures = 0;
  if (from.points().empty() || to.points().empty()) return 0.0;
  return RmsSampleDistance(SampleSurface(from, sampling, threads, max_samples), to, threads,
                           failures);
}

StatusOr<GeometryErrors> ComputeGeometryErrors(const PointList &original, const PointList &decoded,
                                               const MetricsOptions &options) {
  HF_RETURN_IF_ERROR(ValidatePoints(original, "original"));
  HF_RETURN_IF_ERROR(ValidatePoints(decoded, "decoded"));
  HF_RETURN_IF_ERROR(ValidateNormals(options.original_normals, original.size(), "original"));
  HF_RETURN_IF_ERROR(ValidateNormals(options.decoded_normals, decoded.size(), "decoded"));

  GeometryErrors e;
  e.original_points = original.size();
  e.decoded_points = decoded.size();
  e.bbox_diagonal = ComputeBoundingBox(original).diagonal();
  if (!(e.bbox_diagonal > 0.0)) {
    return InvalidArgument(
        "original bounding box has zero diagonal (all points coincide): no PSNR peak");
  }
  const int threads = options.threads;

  // The exact mesh error needs a mesh with usable faces; without one it is left out.
  std::unique_ptr<TriangleMeshDistance> built_mesh;
  const TriangleMeshDistance *mesh = options.original_mesh_distance;
  if (mesh == nullptr && options.original_mesh != nullptr) {
    StatusOr<TriangleMeshDistance> built =
        TriangleMeshDistance::Build(options.original_mesh->vertices, options.original_mesh->faces,
                                    threads, TriangleMeshDistance::FaceIndices::kDropped);
    if (!built.ok()) return InvalidArgument("original " + built.status().message());
    built_mesh.reset(new TriangleMeshDistance(std::move(built).value()));
    mesh = built_mesh.get();
  }
  e.has_mesh = mesh != nullptr && !mesh->empty();
  if (mesh != nullptr) {
    e.mesh_faces = mesh->faces_used();
    e.mesh_faces_skipped = mesh->faces_skipped();
  }

  // The MLS surfaces own k-d trees; the MPEG measures reuse them when both are computed.
  // The reverse term of e_mesh_sym is an MLS term: the original vertices to S(P̂).
  const bool need_surfaces = options.compute_mls || e.has_mesh;
  std::unique_ptr<MlsSurface> original_surface, decoded_surface;
  std::unique_ptr<KdTree3> original_tree, decoded_tree;
  MlsOptions mls_options = options.mls;
  mls_options.threads = threads;
  if (need_surfaces) {
    original_surface.reset(new MlsSurface(original, mls_options));
    decoded_surface.reset(new MlsSurface(decoded, mls_options));
  } else {
    original_tree.reset(new KdTree3(original));
    decoded_tree.reset(new KdTree3(decoded));
  }
  const KdTree3 &original_index = original_surface ? original_surface->tree() : *original_tree;
  const KdTree3 &decoded_index = decoded_surface ? decoded_surface->tree() : *decoded_tree;

  if (options.compute_mls) {
    e.rms_decoded_to_original =
        RmsSurfaceDistance(*decoded_surface, *original_surface, options.mls_sampling, threads,
                           &e.mls_failures_decoded);
    e.rms_original_to_decoded =
        RmsSurfaceDistance(*original_surface, *decoded_surface, options.mls_sampling, threads,
                           &e.mls_failures_original);
    e.e_rms = std::max(e.rms_decoded_to_original, e.rms_original_to_decoded);
    e.e_units = e.e_rms / (1e-4 * e.bbox_diagonal);
    e.psnr = Psnr(e.bbox_diagonal, e.e_rms);
  }

  if (e.has_mesh) {
    e.e_mesh_reverse =
        options.compute_mls && options.mls_sampling == MlsSampling::kRawPoints
            ? e.rms_original_to_decoded
            : RmsSurfaceDistance(*original_surface, *decoded_surface, MlsSampling::kRawPoints,
                                 threads, nullptr);
    const PointsToMeshDistance to_mesh = MeasurePointsToMesh(*mesh, decoded, threads);
    const double unit = 1e-4 * e.bbox_diagonal;
    e.e_mesh_rms = to_mesh.rms;
    e.e_mesh_max = to_mesh.max;
    e.e_mesh_border_points = to_mesh.border_points;
    e.e_mesh_border_fraction = to_mesh.border_fraction;
    e.e_mesh_sym = std::max(e.e_mesh_rms, e.e_mesh_reverse);
    e.e_mesh_reverse_units = e.e_mesh_reverse / unit;
    e.e_mesh_rms_units = e.e_mesh_rms / unit;
    e.e_mesh_max_units = e.e_mesh_max / unit;
    e.e_mesh_sym_units = e.e_mesh_sym / unit;
    e.e_mesh_rms_psnr = Psnr(e.bbox_diagonal, e.e_mesh_rms);
    e.e_mesh_sym_psnr = Psnr(e.bbox_diagonal, e.e_mesh_sym);
  }

  if (options.compute_mpeg) {
    const PointList original_normals = TargetNormals(
        original, options.original_normals, original_index, options.normal_neighbours, threads);
    const PointList decoded_normals = TargetNormals(decoded, options.decoded_normals, decoded_index,
                                                    options.normal_neighbours, threads);
    const Direction to_original =
        MeasureNearest(decoded, original, original_index, original_normals, threads);
    const Direction to_decoded =
        MeasureNearest(original, decoded, decoded_index, decoded_normals, threads);
    e.d1_mse_decoded_to_original = to_original.d1_mse;
    e.d1_mse_original_to_decoded = to_decoded.d1_mse;
    e.d2_mse_decoded_to_original = to_original.d2_mse;
    e.d2_mse_original_to_decoded = to_decoded.d2_mse;
    e.d1_rms = std::sqrt(std::max(to_original.d1_mse, to_decoded.d1_mse));
    e.d2_rms = std::sqrt(std::max(to_original.d2_mse, to_decoded.d2_mse));
    e.d1_psnr = Psnr(e.bbox_diagonal, e.d1_rms);
    e.d2_psnr = Psnr(e.bbox_diagonal, e.d2_rms);
    e.hausdorff_decoded_to_original = to_original.hausdorff;
    e.hausdorff_original_to_decoded = to_decoded.hausdorff;
    e.hausdorff = std::max(to_original.hausdorff, to_decoded.hausdorff);
  }
  return e;
}

}  // namespace hf
