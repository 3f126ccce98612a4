#include "hfcore/geometry/height_field_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <Eigen/Eigenvalues>

#include "hfcore/geometry/knn_graph.h"
#include "hfcore/geometry/normals.h"
#include "hfcore/parallel.h"

namespace hf {
namespace {

using Clock = std::chrono::steady_clock;

class StageClock {
 public:
  StageClock(const HeightFieldOptions &options, HeightFieldReport *report)
      : options_(options), report_(report), start_(Clock::now()) {}
  void Done(const char *stage) {
    const Clock::time_point now = Clock::now();
    StageTiming timing{stage, std::chrono::duration<double>(now - start_).count()};
    start_ = now;
    report_->stages.push_back(timing);
    if (options_.on_stage) options_.on_stage(timing);
  }

 private:
  const HeightFieldOptions &options_;
  HeightFieldReport *report_;
  Clock::time_point start_;
};

Status CheckInput(const PointList &points, const PointList *normals, size_t min_points) {
  if (points.empty()) return InvalidArgument("height-field builder: no input points");
  for (size_t i = 0; i < points.size(); ++i) {
    if (!std::isfinite(points[i].x()) || !std::isfinite(points[i].y()) ||
        !std::isfinite(points[i].z())) {
      return InvalidArgument("height-field builder: point " + std::to_string(i) +
                             " has a non-finite coordinate");
    }
  }
  if (points.size() < min_points) {
    return InvalidArgument("height-field builder: needs at least " + std::to_string(min_points) +
                           " points to fit a surface, got " + std::to_string(points.size()));
  }
  if (normals != nullptr) {
    if (normals->size() != points.size()) {
      return InvalidArgument("height-field builder: " + std::to_string(normals->size()) +
                             " normals for " + std::to_string(points.size()) + " points");
    }
    for (size_t i = 0; i < normals->size(); ++i) {
      const double len = (*normals)[i].norm();
      if (!(len > 1e-12) || !std::isfinite(len)) {
        return InvalidArgument("height-field builder: normal " + std::to_string(i) +
                               " is zero or non-finite");
      }
    }
  }
  // A surface needs two independent directions: reject coincident and collinear sets.
  Vec3 mean = Vec3::Zero();
  for (const Vec3 &p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3 &p : points) cov.noalias() += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov, Eigen::EigenvaluesOnly);
  const Vec3 eval = solver.eigenvalues();
  if (!(eval[2] > 0.0)) {
    return InvalidArgument("height-field builder: all points are at the same position");
  }
  if (!(eval[1] > 1e-12 * eval[2])) {
    return InvalidArgument("height-field builder: the points are collinear (no surface)");
  }
  return Status::Ok();
}

int GraphNeighbours(const HeightFieldOptions &options, bool orient) {
  return std::max({options.normal_neighbours - 1, orient ? options.orientation.neighbours : 0,
                   options.partition.boundary_neighbours});
}

}  // namespace

StatusOr<std::unique_ptr<SurfaceAnalysis>> AnalyzeSurface(const PointList &points,
                                                          const PointList *normals,
                                                          const HeightFieldOptions &options) {
  if (options.normal_neighbours < 3) {
    return InvalidArgument("height-field builder: normal_neighbours must be at least 3");
  }
  HF_RETURN_IF_ERROR(
      CheckInput(points, normals, static_cast<size_t>(std::max(4, options.mls.min_neighbours))));
  const int threads = ResolveThreadCount(options.threads);
  auto analysis = std::make_unique<SurfaceAnalysis>();
  analysis->points = &points;
  HeightFieldReport stage_report;
  StageClock clock(options, &stage_report);

  // MLS surface of all input points; its k-d tree serves the neighbour graph too. Its
  // spacings are made on a thread of their own beside the normals' orientation, which is
  // mostly serial (its spanning tree: dragon 0.46 s).
  MlsOptions mls_options = options.mls;
  mls_options.threads = threads;
  analysis->surface =
      std::make_unique<MlsSurface>(points, mls_options, MlsSurface::TreeOnly{});
  const MlsSurface &surface = *analysis->surface;
  clock.Done("mls");

  const bool estimate = normals == nullptr;
  const bool orient = estimate || options.reorient_input_normals;
  analysis->normals_estimated = estimate;
  analysis->graph = BuildKnnGraph(points, surface.tree(), GraphNeighbours(options, orient), threads);
  const KnnGraph &graph = analysis->graph;
  clock.Done("neighbours");

  PointList &oriented = analysis->oriented;
  oriented.resize(points.size());
  if (estimate) {
    ParallelForRange(points.size(), threads, 2048, [&](size_t begin, size_t end) {
      std::vector<Neighbour> nb;
      for (size_t i = begin; i < end; ++i) {
        nb.clear();
        nb.push_back({static_cast<uint32_t>(i), 0.0});
        const uint32_t count = graph.count(i, options.normal_neighbours - 1);
        for (uint32_t e = 0; e < count; ++e) {
          const uint32_t slot = graph.begin(i) + e;
          nb.push_back({graph.neighbours[slot], 0.0});
        }
        oriented[i] = PcaNormal(points, nb);
      }
    });
  } else {
    for (size_t i = 0; i < points.size(); ++i) oriented[i] = (*normals)[i].normalized();
  }
  clock.Done("normals");
  MlsSurface *const surface_to_finish = analysis->surface.get();
  Status orientation_status = Status::Ok();
  RunSideBySide(
      threads, [surface_to_finish] { surface_to_finish->MakeSpacings(); },
      [&] {
        if (!orient) return;
        OrientationOptions orientation = options.orientation;
        orientation.threads = threads;
        orientation_status =
            OrientNormals(points, graph, orientation, &oriented, &analysis->orientation);
      });
  HF_RETURN_IF_ERROR(orientation_status);
  clock.Done("orientation");
  analysis->stages = std::move(stage_report.stages);
  return analysis;
}

namespace {

int GridNeighbours(const HeightFieldOptions &options) {
  return std::max(3, options.partition.boundary_neighbours);
}

}  // namespace

void KeepForGrids(const HeightFieldOptions &options, SurfaceAnalysis *analysis) {
  if (options.parameterization.trim_support) return;
  const int limit = GridNeighbours(options);
  if (limit >= analysis->graph.k) return;
  analysis->graph.Truncate(limit);
  analysis->neighbour_limit = limit;
}

StatusOr<HeightFieldResult> BuildHeightFields(const PointList &points, const PointList *normals,
                                              const HeightFieldOptions &options) {
  const Clock::time_point t_total = Clock::now();
  std::unique_ptr<SurfaceAnalysis> own_analysis;
  const SurfaceAnalysis *analysis = options.analysis;
  if (analysis == nullptr) {
    HF_ASSIGN_OR_RETURN(own_analysis, AnalyzeSurface(points, normals, options));
    analysis = own_analysis.get();
  } else if (analysis->points != &points || analysis->surface == nullptr ||
             analysis->normals_estimated != (normals == nullptr) ||
             analysis->graph.k != GraphNeighbours(options, analysis->normals_estimated ||
                                                               options.reorient_input_normals)) {
    return InvalidArgument(
        "height-field builder: the surface analysis was made from other points or options");
  } else if (analysis->neighbour_limit >= 0 &&
             (options.parameterization.trim_support ||
              GridNeighbours(options) > analysis->neighbour_limit)) {
    return InvalidArgument(
        "height-field builder: the surface analysis was cut for options without the support "
        "trim and with at most " + std::to_string(analysis->neighbour_limit) +
        " boundary neighbours");
  }
  const int threads = ResolveThreadCount(options.threads);
  HeightFieldResult result;
  HeightFieldReport &report = result.report;
  report.input_points = points.size();
  report.bbox_diagonal = ComputeBoundingBox(points).diagonal();
  report.normals_estimated = analysis->normals_estimated;
  report.orientation = analysis->orientation;
  report.stages = analysis->stages;  // their time, once, whether made here or by the caller
  StageClock clock(options, &report);
  const MlsSurface &surface = *analysis->surface;
  const KnnGraph &graph = analysis->graph;
  const PointList &oriented = analysis->oriented;
  const int graph_k = graph.k;

  PartitionOptions partition_options = options.partition;
  partition_options.threads = threads;
  // The minimum sizes count cells at one cell per point: on a sparser grid the same number of
  // cells takes more points. A patch of a few cells costs its frame and mask border all the
  // same (dragon at 0.12 cells per point and 0.5 bpp: 106 fewer patches, e_mesh_sym 3.72 ->
  // 3.4).
  const double scale = options.parameterization.sampling_scale;
  const double cells_per_point = scale > 0.0 ? std::min(1.0, scale) : 1.0;  // else refused below
  partition_options.min_patch_points = static_cast<size_t>(
      std::llround(static_cast<double>(options.partition.min_patch_points) / cells_per_point));
  const size_t gap_min_cluster_points = static_cast<size_t>(
      std::llround(static_cast<double>(options.gap_min_cluster_points) / cells_per_point));
  Partition partition;
  {
    std::lock_guard<std::mutex> lock(analysis->partition_mutex);
    PartitionStartPtr &start = analysis->partition_start;
    if (start == nullptr || !SameStart(StartOptions(*start), partition_options)) {
      start.reset();
      HF_ASSIGN_OR_RETURN(start, StartPartition(points, oriented, graph, partition_options));
    }
    HF_ASSIGN_OR_RETURN(partition, FinishPartition(*start, partition_options));
  }
  report.partition = partition.stats;
  clock.Done("partition");

  const double fallback_density =
      surface.median_spacing() > 0.0 ? surface.median_spacing() : 1e-3 * report.bbox_diagonal;
  // Parameterization per cluster (independent), then the caller's frame adjustment in order
  // (patch numbers continue across calls), then the masks from the final frames, then the
  // resampling: cells of one patch in parallel, patches in order.
  size_t next_patch_number = 0;
  // Owner (patch number) of every input point, for the support trim at seams.
  constexpr uint32_t kNoOwner = 0xffffffffu;
  std::vector<uint32_t> owner(points.size(), kNoOwner);
  auto build_patches = [&](const std::vector<Cluster> &cluster_set, bool timed) -> Status {
    const size_t clusters = cluster_set.size();
    for (size_t c = 0; c < clusters; ++c)
      for (uint32_t index : cluster_set[c].points)
        owner[index] = static_cast<uint32_t>(next_patch_number + c);
    // Neighbouring points of each cluster (two rings of the k-nn graph) that belong to
    // another patch and face the same way: where the support meets them it is a seam.
    std::vector<std::vector<uint32_t>> foreign(clusters);
    if (options.parameterization.trim_support) {
      ParallelForRange(clusters, threads, 1, [&](size_t begin, size_t end) {
        for (size_t c = begin; c < end; ++c) {
          const uint32_t self = static_cast<uint32_t>(next_patch_number + c);
          const Vec3 axis = cluster_set[c].cone.axis.normalized();
          std::vector<uint32_t> &out = foreign[c];
          auto add_neighbours = [&](uint32_t i) {
            for (uint32_t e = graph.begin(i); e < graph.end(i); ++e) {
              const uint32_t q = graph.neighbours[e];
              if (owner[q] != self && oriented[q].dot(axis) > 0.0) out.push_back(q);
            }
          };
          for (uint32_t index : cluster_set[c].points) add_neighbours(index);
          std::sort(out.begin(), out.end());
          out.erase(std::unique(out.begin(), out.end()), out.end());
          const size_t first_ring = out.size();
          for (size_t k = 0; k < first_ring; ++k) add_neighbours(out[k]);
          std::sort(out.begin(), out.end());
          out.erase(std::unique(out.begin(), out.end()), out.end());
        }
      });
    }
    std::vector<PatchParameterization> params(clusters);
    std::vector<PatchFrame> frames(clusters);
    std::vector<std::vector<uint8_t>> masks(clusters);
    std::vector<size_t> untrimmed_cells(clusters, 0);
    const size_t first_number = next_patch_number;
    auto parameterize = [&](const ParameterizationOptions &popts) -> Status {
      std::vector<Status> errors(clusters);
      ParallelForRange(clusters, threads, 1, [&](size_t begin, size_t end) {
        for (size_t c = begin; c < end; ++c) {
          StatusOr<PatchParameterization> p =
              ParameterizeCluster(points, cluster_set[c].points, cluster_set[c].cone.axis, popts,
                                  fallback_density, &foreign[c], &oriented, &surface.tree());
          if (p.ok())
            params[c] = std::move(p).value();
          else
            errors[c] = p.status();
        }
      });
      for (const Status &s : errors) HF_RETURN_IF_ERROR(s);
      for (size_t c = 0; c < clusters; ++c) {
        const size_t number = first_number + c;
        frames[c] = options.adjust_frame ? options.adjust_frame(number, params[c].frame)
                                         : params[c].frame;
        const Status valid = frames[c].Validate();
        if (!valid.ok()) {
          return InvalidArgument("height-field builder: adjusted frame of patch " +
                                 std::to_string(number) + " is invalid: " + valid.message());
        }
      }
      ParallelForRange(clusters, threads, 1, [&](size_t begin, size_t end) {
        for (size_t c = begin; c < end; ++c) {
          const SupportTrim trim = MakeSupportTrim(popts, params[c].density, &foreign[c],
                                                   &oriented, &surface.tree());
          masks[c] = ComputeSupportMask(frames[c], points, cluster_set[c].points,
                                        params[c].support_radius, &trim, &untrimmed_cells[c]);
        }
      });
      return Status::Ok();
    };
    HF_RETURN_IF_ERROR(parameterize(options.parameterization));
    if (options.parameterization.trim_support && options.max_trimmed_fraction < 1.0) {
      // Open borders are a thin band of the support; where the trim takes much more, it
      // follows gaps of an anisotropic sampling (dragon's scan rows: 39 % of the support,
      // tripling the mask bits), not borders, and these clusters go untrimmed.
      size_t kept = 0, full = 0;
      for (size_t c = 0; c < clusters; ++c) {
        kept += static_cast<size_t>(std::count(masks[c].begin(), masks[c].end(), 1));
        full += untrimmed_cells[c];
      }
      if (full > 0 && double(full - kept) > options.max_trimmed_fraction * double(full)) {
        ParameterizationOptions untrimmed = options.parameterization;
        untrimmed.trim_support = false;
        HF_RETURN_IF_ERROR(parameterize(untrimmed));
        report.trim_abandoned = true;
      }
    }
    next_patch_number += clusters;
    if (timed) clock.Done("parameterization");
    // Patches resample independently: small ones side by side, one thread each (a patch of a
    // few hundred cells leaves a thread idle when split by cells), large ones one at a time
    // with every thread on their cells. Either way each cell's result is the same.
    constexpr size_t kLargePatchCells = 16384;
    std::vector<StatusOr<ResampledGrid>> grids(
        clusters, StatusOr<ResampledGrid>(InternalError("height-field builder: not resampled")));
    auto resample = [&](size_t c, int cell_threads) {
      grids[c] = ResamplePatch(frames[c], masks[c], surface, points, oriented,
                               cluster_set[c].points, params[c].density, report.bbox_diagonal,
                               options.resampling, cell_threads, options.reference_mesh);
    };
    std::vector<size_t> small;
    for (size_t c = 0; c < clusters; ++c) {
      if (masks[c].size() >= kLargePatchCells)
        resample(c, threads);
      else
        small.push_back(c);
    }
    ParallelForRange(small.size(), threads, 1, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k) resample(small[k], 1);
    });
    for (size_t c = 0; c < clusters; ++c) {
      const Cluster &cluster = cluster_set[c];
      HF_ASSIGN_OR_RETURN(ResampledGrid grid, std::move(grids[c]));
      report.resampling.Add(grid.counts);
      PatchReport pr;
      pr.source_points = static_cast<uint32_t>(cluster.points.size());
      pr.cone_angle_degrees = cluster.cone.AngleDegrees();
      pr.width = frames[c].width;
      pr.height = frames[c].height;
      pr.cell_size = frames[c].cell_size;
      pr.density = params[c].density;
      pr.support_cells = static_cast<size_t>(std::count(masks[c].begin(), masks[c].end(), 1));
      pr.resampled = grid.counts.resampled;
      pr.dropped = grid.counts.dropped();
      report.support_cells += pr.support_cells;
      masks[c].clear();
      masks[c].shrink_to_fit();
      if (grid.counts.resampled == 0) {
        ++report.empty_patches_removed;
        continue;
      }
      Patch patch;
      patch.frame = frames[c];
      patch.mask = std::move(grid.mask);
      patch.heights = std::move(grid.heights);
      patch.cluster_index = static_cast<uint32_t>(first_number + c);
      patch.source_points = pr.source_points;
      patch.cone_angle_degrees = pr.cone_angle_degrees;
      result.patches.patches.push_back(std::move(patch));
      report.patches.push_back(pr);
    }
    if (timed) clock.Done("resampling");
    return Status::Ok();
  };
  HF_RETURN_IF_ERROR(build_patches(partition.clusters, true));

  // Gap filling: partition the uncovered points again and give them patches of their own.
  for (int round = 0; round < options.gap_fill_rounds; ++round) {
    std::vector<uint32_t> patch_of_point;
    const PointList resampled = ReconstructPoints(result.patches, &patch_of_point);
    if (resampled.empty()) break;
    const KdTree3 resampled_tree(resampled);
    // Covered: some resampled point nearby belongs to a patch whose axis the point's normal
    // could belong to. Near thin parts the nearest resampled points often sample the other
    // side, which leaves this side a hole although points are close.
    const double min_axis_dot = std::cos(
        std::min(89.0, options.partition.max_merge_angle_degrees + 5.0) * 3.14159265358979323846 /
        180.0);
    // Below one cell per point the cells are 1/sqrt(scale) input spacings apart and a point
    // between them is no gap, else every coarse grid breeds gap patches (dragon at 0.12 cells
    // per point: 651 patches instead of 435). The radius grows half as fast as the spacing:
    // at the full 1/sqrt(scale) the holes a sparse grid leaves at thin parts stay (dragon at
    // scale 0.5 and 2 bpp: e_mesh_sym 0.96, at this radius 0.80; at 0.12 and 0.5 bpp even).
    const double spacing_ratio = std::pow(cells_per_point, -0.25);
    std::vector<uint8_t> uncovered(points.size(), 0);
    ParallelForRange(points.size(), threads, 4096, [&](size_t begin, size_t end) {
      std::vector<Neighbour> near;
      for (size_t i = begin; i < end; ++i) {
        resampled_tree.Radius(points[i], options.gap_factor * spacing_ratio * surface.spacing(i),
                              &near);
        bool covered = false;
        for (const Neighbour &nb : near) {
          const Vec3 &axis = result.patches.patches[patch_of_point[nb.index]].frame.n;
          if (axis.dot(oriented[i]) >= min_axis_dot) {
            covered = true;
            break;
          }
        }
        uncovered[i] = !covered;
      }
    });
    std::vector<uint32_t> gap_index;  // subset -> input index
    for (size_t i = 0; i < points.size(); ++i)
      if (uncovered[i]) gap_index.push_back(static_cast<uint32_t>(i));
    report.gap_points += gap_index.size();
    if (gap_index.size() < std::max<size_t>(gap_min_cluster_points, 4)) break;
    PointList gap_points(gap_index.size()), gap_normals(gap_index.size());
    for (size_t k = 0; k < gap_index.size(); ++k) {
      gap_points[k] = points[gap_index[k]];
      gap_normals[k] = oriented[gap_index[k]];
    }
    const KdTree3 gap_tree(gap_points);
    const KnnGraph gap_graph = BuildKnnGraph(gap_points, gap_tree,
                                             std::min<int>(graph_k, static_cast<int>(gap_points.size()) - 1),
                                             threads);
    auto gap_partition = PartitionPointSet(gap_points, gap_normals, gap_graph, partition_options);
    if (!gap_partition.ok()) break;  // gaps stay: the first round's patches are still valid
    std::vector<Cluster> gap_clusters;
    for (Cluster &cluster : gap_partition.value().clusters) {
      if (cluster.points.size() < gap_min_cluster_points) continue;
      for (uint32_t &index : cluster.points) index = gap_index[index];
      gap_clusters.push_back(std::move(cluster));
    }
    const size_t before = result.patches.patches.size();
    HF_RETURN_IF_ERROR(build_patches(gap_clusters, false));
    report.gap_patches += result.patches.patches.size() - before;
  }
  clock.Done("gap filling");
  report.patch_count = result.patches.patches.size();
  report.resampled_points = report.resampling.resampled;
  if (report.resampled_points == 0) {
    return InvalidArgument(
        "height-field builder: no cell could be resampled on the MLS surface (the points do not "
        "sample a surface)");
  }
  result.cluster_of_point = std::move(partition.cluster_of_point);
  report.total_seconds = std::chrono::duration<double>(Clock::now() - t_total).count();
  // A shared analysis was made before this call: its stages are listed, so they count too.
  if (own_analysis == nullptr)
    for (const StageTiming &s : analysis->stages) report.total_seconds += s.seconds;
  return result;
}

std::string FormatReport(const HeightFieldReport &r) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line),
                "input %zu points, d_B %.6g, normals %s; %zu patches (%zu split leaves, %zu "
                "pieces after %zu height-field cuts, %zu merges of which %zu small, %zu undone, "
                "merge cone %.1f deg)\n",
                r.input_points, r.bbox_diagonal, r.normals_estimated ? "estimated" : "given",
                r.patch_count, r.partition.split_leaves, r.partition.connected_pieces,
                r.partition.height_field_cuts, r.partition.merges, r.partition.small_merges,
                r.partition.merges_undone, r.partition.final_merge_angle_degrees);
  out += line;
  std::snprintf(line, sizeof(line),
                "support %zu cells, resampled %zu points (%.2f%% of input, %zu approximate, %zu on the "
                "reference mesh, %zu of them from the start height); "
                "dropped: %zu not converged, %zu non-finite, %zu outside, %zu steep, %zu off the "
                "mesh; %.2f "
                "projections per cell; gap filling: %zu uncovered points, %zu patches%s\n",
                r.support_cells, r.resampled_points,
                r.input_points ? 100.0 * r.resampled_points / r.input_points : 0.0,
                r.resampling.approximate, r.resampling.on_mesh, r.resampling.from_start,
                r.resampling.not_converged, r.resampling.non_finite, r.resampling.outside,
                r.resampling.steep, r.resampling.off_mesh,
                r.support_cells ? double(r.resampling.projections) / r.support_cells : 0.0,
                r.gap_points, r.gap_patches,
                r.trim_abandoned ? "; border trim abandoned: it took too much of the support "
                                   "(sampling gaps, not borders)"
                                 : "");
  out += line;
  for (const StageTiming &s : r.stages) {
    std::snprintf(line, sizeof(line), "  %-17s %8.3f s\n", s.stage.c_str(), s.seconds);
    out += line;
  }
  std::snprintf(line, sizeof(line), "  %-17s %8.3f s\n", "total", r.total_seconds);
  out += line;
  return out;
}

}  // namespace hf
