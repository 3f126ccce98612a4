// Geometry error of a decoded point set against the original (paper Section 2.1 and the
// MPEG D1/D2 measures). Every number is defined in docs/metrics.md.
#ifndef HFCORE_METRICS_H_
#define HFCORE_METRICS_H_

#include <cstddef>

#include "hfcore/geometry/mls.h"
#include "hfcore/mesh_distance.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

// Which points stand for a surface S(P) in the one-sided MLS terms d(Ŝ,S) and d(S,Ŝ).
enum class MlsSampling {
  // The points of P projected onto their own MLS surface S(P): true samples of the surface,
  // so a set against itself scores 0 and scan roughness below the kernel scale does not put a
  // floor under the error (the paper: "computed by sampling the surface Ŝ"). Default.
  kSurfaceSamples,
  // The points of P themselves, d(Ŝ,S) = RMS ||p̂ - P_S(p̂)||. Includes the distance of each
  // point to its own MLS surface (2-4 units of 1e-4 d_B on the bunny against itself).
  kRawPoints,
};

struct MetricsOptions {
  int threads = 0;           // <= 0 = all cores
  bool compute_mls = true;   // the paper's E_rms (the expensive part)
  bool compute_mpeg = true;  // D1, D2 and Hausdorff
  MlsSampling mls_sampling = MlsSampling::kSurfaceSamples;
  // MLS surfaces of both sets (kernel, support, iteration); see hfcore/geometry/mls.h.
  MlsOptions mls;
  // D2 needs a normal at every point of the target set. Given normals are used as they are
  // (sign irrelevant, need not be unit length: they are normalised); where none are given they
  // are estimated by PCA of the `normal_neighbours` nearest points (the point included).
  const PointList *original_normals = nullptr;
  const PointList *decoded_normals = nullptr;
  int normal_neighbours = 12;
  // The original as a triangle mesh (when it has faces): enables the exact mesh error e_mesh
  // (docs/metrics.md). Its vertices need not be the original points. A mesh without faces, or
  // with degenerate faces only, leaves has_mesh false. `original_mesh_distance` is the same
  // mesh already built for queries (reused across calls, e.g. by a benchmark); it takes
  // precedence over `original_mesh`.
  const TriangleMesh *original_mesh = nullptr;
  const TriangleMeshDistance *original_mesh_distance = nullptr;
};

struct GeometryErrors {
  double bbox_diagonal = 0;  // d_B of the original: the peak of every PSNR here
  size_t original_points = 0;
  size_t decoded_points = 0;
  // Paper: d(Ŝ,S) = RMS over decoded points of their distance to the MLS surface of the
  // original; d(S,Ŝ) the other way; E_rms = max of the two. PSNR = 20 log10(d_B / E_rms).
  double rms_decoded_to_original = 0;
  double rms_original_to_decoded = 0;
  double e_rms = 0;
  double e_units = 0;  // e_rms in units of 1e-4 * d_B
  double psnr = 0;
  // Samples whose projection failed (too few neighbours, degenerate fit, no convergence):
  // they count with their nearest-neighbour distance instead. Normally well under 1%.
  size_t mls_failures_decoded = 0;
  size_t mls_failures_original = 0;
  // MPEG: symmetric (max of both directions) RMS point-to-point (D1) and point-to-plane (D2),
  // PSNR = 20 log10(d_B / rms). The one-sided values are the MSEs (squared distances).
  double d1_mse_decoded_to_original = 0, d1_mse_original_to_decoded = 0;
  double d2_mse_decoded_to_original = 0, d2_mse_original_to_decoded = 0;
  double d1_rms = 0, d1_psnr = 0;
  double d2_rms = 0, d2_psnr = 0;
  double hausdorff = 0;  // symmetric point-to-point Hausdorff distance
  double hausdorff_decoded_to_original = 0, hausdorff_original_to_decoded = 0;
  // Exact mesh error, only where the original is a mesh with usable faces (has_mesh):
  // e_mesh_rms / e_mesh_max = RMS / max over the decoded points of their exact distance to the
  // original triangles; e_mesh_reverse = RMS over the original vertices (which lie on the mesh)
  // of their distance to the MLS surface of the decoded points, the vertices themselves and not
  // their MLS projections (those are off the mesh by the original MLS surface's own error);
  // e_mesh_sym = max(e_mesh_rms, e_mesh_reverse). *_units in 1e-4 d_B, PSNR = 20 log10(d_B / e).
  bool has_mesh = false;
  size_t mesh_faces = 0;          // faces used
  size_t mesh_faces_skipped = 0;  // degenerate faces (repeated index, zero area)
  double e_mesh_rms = 0, e_mesh_max = 0, e_mesh_reverse = 0, e_mesh_sym = 0;
  double e_mesh_rms_units = 0, e_mesh_max_units = 0, e_mesh_reverse_units = 0,
         e_mesh_sym_units = 0;
  double e_mesh_rms_psnr = 0, e_mesh_sym_psnr = 0;
  // Decoded points beyond an open border of the mesh (their closest point is on a border edge
  // or vertex: past a hole or a scan border), and their share of the squared e_mesh.
  size_t e_mesh_border_points = 0;
  double e_mesh_border_fraction = 0;
};

// A PSNR of identical inputs (error 0) is reported as +infinity.
// Errors: InvalidArgument for an empty set, a non-finite coordinate, an original whose points
// all coincide (d_B = 0), normals whose count does not match their point set, or an original
// mesh with a non-finite vertex or an out-of-range face index.
StatusOr<GeometryErrors> ComputeGeometryErrors(const PointList &original, const PointList &decoded,
                                               const MetricsOptions &options = MetricsOptions());

// One-sided MLS term: RMS over the samples of `from` of ||y - P_to(y)||, P_to the projection
// onto `to`. The samples are the points of `from` (kRawPoints) or their projections onto
// `from` itself (kSurfaceSamples). Where a projection fails the sample counts with its
// distance to the last foot point (see docs/metrics.md); `failures` (optional) receives how many.
// With max_samples > 0 only every k-th point of `from` is a sample, k the smallest stride that
// leaves at most max_samples (an estimate, for searches that evaluate many candidates).
double RmsSurfaceDistance(const MlsSurface &from, const MlsSurface &to, MlsSampling sampling,
                          int threads, size_t *failures = nullptr, size_t max_samples = 0);

// The samples of `from` that RmsSurfaceDistance measures, made once for a set that is
// measured against many others (an encoder's candidates). `own_failed` marks raw points that
// stand in for a failed projection onto `from`.
struct SurfaceSampleSet {
  PointList samples;
  std::vector<uint8_t> own_failed;
};
SurfaceSampleSet SampleSurface(const MlsSurface &from, MlsSampling sampling, int threads,
                               size_t max_samples = 0);
// RmsSurfaceDistance of samples made by SampleSurface: the same value.
double RmsSampleDistance(const SurfaceSampleSet &from, const MlsSurface &to, int threads,
                         size_t *failures = nullptr);

}  // namespace hf

#endif  // HFCORE_METRICS_H_
