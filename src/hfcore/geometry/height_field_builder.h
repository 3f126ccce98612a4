// The encoder's geometry pipeline: point set (+ optional normals) -> height-field patch set.
//
//   MLS surface -> k-nearest-neighbour graph -> normals (PCA, if not given) -> orientation
//   (if estimated) -> split-and-merge partition -> parameterization (frame, mask) per cluster
//   -> [optional frame adjustment, e.g. quantization, by the caller] -> support mask from the
//   final frame -> MLS resampling per cell.
//
// Every stage is deterministic and gives the same result for any thread count.
#ifndef HFCORE_GEOMETRY_HEIGHT_FIELD_BUILDER_H_
#define HFCORE_GEOMETRY_HEIGHT_FIELD_BUILDER_H_

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hfcore/geometry/knn_graph.h"
#include "hfcore/geometry/mls.h"
#include "hfcore/geometry/orientation.h"
#include "hfcore/geometry/parameterization.h"
#include "hfcore/geometry/partition.h"
#include "hfcore/geometry/resampling.h"
#include "hfcore/patch.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

struct StageTiming {
  std::string stage;  // "mls", "neighbours", "normals", "orientation", "partition", "gap filling",
                      // "parameterization", "resampling"
  double seconds = 0.0;
};

struct SurfaceAnalysis;

struct HeightFieldOptions {
  // k of the PCA normal estimate (the point itself included), when normals are not given.
  int normal_neighbours = 12;
  // Given normals are trusted to be oriented; set this to re-orient them anyway.
  bool reorient_input_normals = false;
  OrientationOptions orientation;
  PartitionOptions partition;
  ParameterizationOptions parameterization;
  ResamplingOptions resampling;
  MlsOptions mls;
  // The surface the points sample, if known (the input's faces; may be null): resampled heights
  // are moved onto it (ResamplePatch). Must outlive BuildHeightFields.
  const TriangleMeshDistance *reference_mesh = nullptr;
  // Threads for every stage (<= 0: all cores); overrides the per-stage `threads` fields.
  int threads = 0;
  // Gap filling: input points with no resampled point within gap_factor times their local
  // spacing (cells dropped at sharp features and thin parts, tiny clusters) are partitioned
  // again into extra patches. Such holes dominate the error of the uncoded set (on the dragon,
  // 0.5% of the points carried half of its squared error). 0 rounds = off.
  int gap_fill_rounds = 1;
  double gap_factor = 1.5;
  // With parameterization.trim_support: if the trim would take more than this fraction of
  // the clusters' support cells (open borders are a thin band of it: bunny 1.3 %, horse 1.7 %,
  // nefertiti 21 %), it is following the gaps of an anisotropic sampling rather than borders
  // (dragon's scan rows: 39 %, mask bits x3) and the clusters are parameterized untrimmed
  // (HeightFieldReport::trim_abandoned). >= 1 = never.
  double max_trimmed_fraction = 0.3;
  size_t gap_min_cluster_points = 3;
  // Called once per cluster, in order (patch = 0, 1, ...), with the parameterization's frame;
  // returns the frame to resample on (e.g. its quantized version). The mask is computed from
  // the returned frame; width/height may be changed too. Must return a valid frame. Clusters
  // whose cells are all dropped yield no patch: Patch::cluster_index tells which call a patch
  // came from.
  std::function<PatchFrame(size_t patch, const PatchFrame &frame)> adjust_frame;
  // Called after every stage (progress reporting).
  std::function<void(const StageTiming &)> on_stage;
  // The MLS surface, neighbour graph and oriented normals of these very points, made by
  // AnalyzeSurface with the same mls, normal and orientation options, or null (computed here).
  // A caller that builds at several sampling scales computes them once. Must outlive the call.
  const SurfaceAnalysis *analysis = nullptr;
};

struct PatchReport {
  uint32_t source_points = 0;     // points of the cluster
  double cone_angle_degrees = 0;  // half apex angle of the cluster's normal cone
  int width = 0, height = 0;      // grid
  double cell_size = 0.0;
  double density = 0.0;      // mu
  size_t support_cells = 0;  // mask of the final frame, before resampling
  size_t resampled = 0;      // masked cells after resampling (= points of the patch)
  size_t dropped = 0;
};

struct HeightFieldReport {
  size_t input_points = 0;
  double bbox_diagonal = 0.0;
  bool normals_estimated = false;
  OrientationStats orientation;
  PartitionStats partition;
  size_t patch_count = 0;
  size_t empty_patches_removed = 0;  // clusters whose every cell was dropped
  size_t gap_points = 0;             // uncovered input points found by gap filling
  size_t gap_patches = 0;            // patches added by gap filling
  bool trim_abandoned = false;       // see HeightFieldOptions::max_trimmed_fraction
  size_t support_cells = 0;
  size_t resampled_points = 0;
  ResamplingCounts resampling;       // totals (dropped cells by reason)
  std::vector<PatchReport> patches;  // in patch order (of the returned set)
  std::vector<StageTiming> stages;
  double total_seconds = 0.0;  // of all the stages listed (a shared analysis's included)
};

struct HeightFieldResult {
  PatchSet patches;
  HeightFieldReport report;
  // Cluster of every input point (the index adjust_frame received, = Patch::cluster_index of
  // the patch made from it, if any).
  std::vector<uint32_t> cluster_of_point;
};

// The stages that depend on the points alone, not on the grid (sampling scale, partition):
// the MLS surface, the k-nn graph, the normals (estimated or given) and their orientation.
struct SurfaceAnalysis {
  const PointList *points = nullptr;  // what it was made from (checked on use)
  std::unique_ptr<MlsSurface> surface;
  KnnGraph graph;
  PointList oriented;  // unit normals, oriented
  bool normals_estimated = false;
  OrientationStats orientation;
  std::vector<StageTiming> stages;  // mls, neighbours, normals, orientation
  int neighbour_limit = -1;  // >= 0: the graph's lists are cut to this many (KeepForGrids)
  // The partition's start (partition.h) of these points and normals: made by the first
  // BuildHeightFields that partitions them, and used by the next ones whose partition options
  // differ in the minimum patch size alone (which the grid's density sets; dragon at 2 bpp:
  // 0.55 of each candidate's 0.75 s of partition). Refers to `oriented`: reset it first.
  mutable std::mutex partition_mutex;
  mutable PartitionStartPtr partition_start;
};

// For a caller that builds grids from one analysis with these options (any sampling scale):
// drops what BuildHeightFields does not read. Without the support trim, which walks whole
// neighbour lists, each list keeps only the partition's first boundary_neighbours (at least
// 3, for its spacing): dragon, 19 -> 9 MB. BuildHeightFields refuses a cut analysis for
// options that need more.
void KeepForGrids(const HeightFieldOptions &options, SurfaceAnalysis *analysis);

// Validates the input as BuildHeightFields does (same errors), then runs those stages.
StatusOr<std::unique_ptr<SurfaceAnalysis>> AnalyzeSurface(const PointList &points,
                                                          const PointList *normals,
                                                          const HeightFieldOptions &options);

// `normals` may be null (estimated) or one finite non-zero vector per point (normalized here).
// Errors: empty input, non-finite coordinates, all points coincident or collinear, too few
// points for an MLS fit, bad normals, bad options, or nothing left after resampling.
StatusOr<HeightFieldResult> BuildHeightFields(const PointList &points, const PointList *normals,
                                              const HeightFieldOptions &options);

// One line per stage and a summary, for logs and tools.
std::string FormatReport(const HeightFieldReport &report);

}  // namespace hf

#endif  // HFCORE_GEOMETRY_HEIGHT_FIELD_BUILDER_H_
