// hfdraco public API: the height-field point-cloud codec (Ochotta & Saupe 2004) as a Draco
// encoding method. Files are Draco containers (.drc).
//
//   draco::EncoderBuffer buffer;
//   hfdraco::HeightFieldEncoderOptions options;   // options.bits_per_point = 2.0 by default
//   draco::Status status = hfdraco::EncodeHeightField(point_cloud, options, &buffer);
//   ...
//   auto decoded = hfdraco::DecodeBuffer(buffer.data(), buffer.size());  // any .drc
//
// Every entry point reports errors as draco::Status with a message; no input makes it crash.
#ifndef HFDRACO_HFDRACO_H_
#define HFDRACO_HFDRACO_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "draco/core/encoder_buffer.h"
#include "draco/core/status.h"
#include "draco/core/status_or.h"
#include "draco/mesh/mesh.h"
#include "draco/point_cloud/point_cloud.h"

namespace hfdraco {

// A mesh's faces prepared as the encoder's reference surface (HeightFieldEncoderOptions::
// reference_surface): their exact distance structure and their share of open-border edges.
// Immutable; it holds no pointer to the mesh.
class ReferenceSurface;

// Errors (INVALID_PARAMETER): a mesh without faces, a non-finite vertex, a face index out of
// range. `threads` <= 0: all cores; the result does not depend on it.
draco::StatusOr<std::shared_ptr<const ReferenceSurface>> MakeReferenceSurface(
    const draco::Mesh &mesh, int threads = 0);

// What EncodeHeightField reports to HeightFieldEncoderOptions::progress while it runs.
struct EncodeProgress {
  // What runs now: a geometry stage ("mls", "neighbours", "normals", "orientation", "partition",
  // "parameterization", "resampling", "gap filling"), then "coding" (embedded streams), "rate
  // trials" (cuts, point layer, wavelet levels), "measuring" (a grid-search candidate's error),
  // "finishing"; "done" with the last call.
  std::string stage;
  // Of the whole encode, in [0, 1]: never decreases from one call to the next, and is 1 in the
  // last call only (stage "done"). An estimate from the stages reached (a stage's typical share
  // of the time), not a clock: the same encode reports the same fractions.
  double fraction = 0.0;
  // With -scale auto the grid density is searched: candidate `candidate` (from 1) of about
  // `candidates` (an estimate: the search stops when the error rises); else 1 of 1.
  int candidate = 1;
  int candidates = 1;
  double sampling_scale = 0.0;  // of the candidate being encoded
};

struct HeightFieldEncoderOptions {
  // Rate target. The default knob is bits per input point over the whole file (8 * bytes /
  // input points). A positive target_bytes replaces it by a file size; a positive target_psnr
  // asks instead for a quality: the paper's PSNR in dB, 20 log10(d_B / E_rms), d_B = bounding
  // box diagonal. all_bitplanes codes every bit plane (finest quality the format allows).
  double bits_per_point = 2.0;
  int64_t target_bytes = 0;
  double target_psnr = 0.0;
  bool all_bitplanes = false;

  // Partition and resampling (0 = codec default).
  double split_angle_degrees = 0.0;  // normal-cone half angle of the split (c0)
  double merge_angle_degrees = 0.0;  // relaxed cone of the merge (c1)
  size_t max_patches = 0;
  // Resampled points per input point (about); 0 = chosen by the rate: 1 below 3 bits per
  // point, else the best of 1, 1.5, 2, 3, 4, 6 up to 0.75 x the target bits per point,
  // measured in the quality metric (docs/geometry.md, "Grid density by rate").
  double sampling_scale = 0.0;

  // What -psnr targets and what the resampling optimises for (docs/metrics.md):
  //  kPoints: the decoded points as points — e_mesh_sym against the input's faces when it has
  //    any (the resampled heights are then put on the mesh itself), else the decoded points'
  //    distance to the input's MLS surface with the same reverse term. Default: what a user
  //    who renders, meshes or measures D1/D2 on the points gets.
  //  kMls: the paper's E_rms, the MLS surface of the decoded points against that of the input
  //    (which smooths the coding noise away; heights are precompensated for that smoothing).
  enum class QualityMetric { kPoints, kMls };
  QualityMetric quality_metric = QualityMetric::kPoints;
  // The surface the points sample, if known (e.g. the mesh the points are the vertices of). If
  // null and the input itself is a draco::Mesh with faces, its faces are used. Only kPoints
  // uses it. Must outlive the call.
  const draco::Mesh *reference_mesh = nullptr;
  // The same surface prepared beforehand (MakeReferenceSurface), used instead of
  // reference_mesh and of the input's faces: the mesh may then be freed before the encode
  // (dragon: 17 MB less at the encoder's peak), and one preparation serves several encodes.
  std::shared_ptr<const ReferenceSurface> reference_surface;

  // Open borders: support cells beyond where the input surface ends (holes, scan borders) are
  // left out (docs/geometry.md). 1 = on, 0 = off, -1 = automatic: on for point clouds and for
  // meshes whose faces show open borders (>= 0.1 % of the edges), off for closed meshes, where
  // the trim has no border to find but still cuts at thin parts (dragon: masks +40 %).
  int trim_borders = -1;

  // Height correction against the MLS smoothing of the decoded points (iterations, 0 = off;
  // -1 = by the quality metric: 1 for kMls and for kPoints against a mesh (the decoded
  // points' surface then passes closer to the vertices), 0 for kPoints without faces).
  int precompensation_iterations = -1;

  // Wavelet: shape-adaptive DWT (default) or the paper's zero padding.
  bool zero_padding = false;
  int wavelet_levels = 4;

  // Colours (the input's first COLOR attribute of 3 or 4 components, uint8, uint16 or
  // float): kHeightField codes them on the patch grids (docs/colour.md), each decoded point
  // getting the kernel-weighted mean of the input colours around it, into an 8-bit R'G'B'
  // COLOR attribute; kDraco carries them like the other attributes (below).
  enum class ColourCodec { kHeightField, kDraco };
  ColourCodec colour_codec = ColourCodec::kHeightField;
  // With kHeightField and a rate target (bits_per_point or target_bytes, which stay the whole
  // file's): colour_bits_per_point > 0 pins the colour section's share (bits per input
  // point); else the split maximises geometry PSNR + colour_weight x colour PSNR (the
  // (6 Y + Cb + Cr) / 8 weighted colour error), docs/colour.md.
  double colour_weight = 1.0;
  double colour_bits_per_point = 0.0;

  // Normals of the decoded points. kCoded: the input's normals (if any), carried from the
  // nearest input point by Draco's coder (-qn). kDerived: normals the decoder derives from the
  // decoded height fields (zero bits; the layer's points from their nearest patch points),
  // whether or not the input has any; the input's are not coded.
  enum class NormalsMode { kCoded, kDerived };
  NormalsMode normals = NormalsMode::kCoded;

  // Other attributes (normals, colours, ...) are carried to the decoded points from the
  // nearest input point and coded with Draco's sequential coders, quantized like
  // draco_encoder does (-qn, -qt, -qg; <= 0 means no quantization).
  int normal_quantization_bits = 8;
  int tex_coord_quantization_bits = 10;
  int generic_quantization_bits = 8;
  // Draco speed = 10 - level, for those attributes; and how much of the grid-density search
  // and of the trials run: from 7 all of it, 4-6 no runner-up trials, 1-3 no trials, 0 no
  // search (hfdraco_encoder -cl; README).
  int compression_level = 7;

  int threads = 0;  // <= 0: all cores; the output does not depend on it
  // The report's error figures that the encode itself does not need are measured only if
  // true and a report is asked for: measured_e_rms_units under kPoints (measured_points_units
  // under kMls), the figure of a searched file whose trials no other finalist's result was
  // compared with, and the border/interior split. False leaves them 0 and saves their time,
  // for a pipeline that measures with its own tools (dragon at 2 bpp: about 10 % of the
  // encode). The file does not depend on it.
  bool measure_all_errors = true;
  // Progress lines (stage names and times); may be empty.
  std::function<void(const std::string &)> log;
  // Progress as a fraction (see EncodeProgress); may be empty. Called about a dozen times per
  // grid-density candidate, never concurrently, and once with fraction 1 when the encode
  // succeeds (not after an error). It does not change the output. ResampleHeightFields does
  // not call it.
  std::function<void(const EncodeProgress &)> progress;
};

struct HeightFieldEncodeReport {
  size_t input_points = 0;
  size_t output_points = 0;  // decoded points: masked cells and the point layer's
  size_t patches = 0;
  // Where the input points went: input points farther than a cell from every patch point are
  // uncovered; of those, the ones worth their bits at the rate go into the point layer
  // (layer_points after merging those in one cell), the rest are left out.
  size_t uncovered_points = 0;
  size_t dropped_patches = 0;  // patches of a few points left to the layer (cheaper there)
  size_t fewer_level_patches = 0;  // patches whose wavelet has fewer levels (chosen by rate)
  size_t left_out_points = 0;  // uncovered, not in the layer
  size_t layer_points = 0;
  size_t layer_bits = 0;
  double layer_step = 0.0;  // cell side of the layer's quantization (0 without a layer)
  size_t file_bytes = 0;
  // Bits by part (paper Table 1): Draco container and other attributes, stream header,
  // plane parameters (patch headers), masks, wavelet stream headers, wavelet data; the point
  // layer's are layer_bits.
  size_t container_bits = 0;
  // The part of container_bits that the attributes Draco's coder carries take (normals,
  // stock-coded colours, a LAS file's GENERIC attributes...): container_bits less 1024 for
  // Draco's header and metadata, an estimate.
  size_t other_attribute_bits = 0;
  size_t stream_header_bits = 0;
  size_t patch_header_bits = 0;
  size_t mask_bits = 0;
  size_t wavelet_header_bits = 0;
  size_t wavelet_bits = 0;
  double target_bits_per_point = 0.0;  // what was asked (0 for a quality target)
  bool target_met = true;
  // With a PSNR target or a searched grid density (-scale auto at -cl 1 and above): the E_rms
  // reached (the metric of hfdraco_metrics, on a subsample of at most 40,000 points per
  // direction), units of 1e-4 * d_B; 0 otherwise, and where measure_all_errors is false
  // (there, with a searched grid density, both may be 0).
  double measured_e_rms_units = 0.0;
  // The same, the points figure (QualityMetric::kPoints: e_mesh_sym where the input has
  // faces), same units and sampling; with a PSNR target `psnr_metric_units` is the one targeted.
  double measured_points_units = 0.0;
  bool points_against_mesh = false;  // the points figure used the reference mesh
  double psnr_metric_units = 0.0;
  // Encoder's estimate: RMS height error of the decoded against the resampled heights, in
  // units of 1e-4 * d_B (the resampling error is not included).
  double estimated_height_rms_units = 0.0;
  double bbox_diagonal = 0.0;
  double sampling_scale = 0.0;  // the grid density used
  size_t scales_tried = 1;      // grid densities encoded to choose it (-scale auto)
  // A size target no grid density could meet: the smallest file found (bytes), else 0.
  size_t smallest_reachable_bytes = 0;
  // The file is smaller than asked: every bit plane of every patch is coded, so more bits
  // would buy nothing at this grid density (a larger sampling scale may use them).
  bool rate_saturated = false;
  // With a reference mesh (and measure_all_errors): decoded points within 2 cells of a patch's
  // mask border (seams and open borders) and their RMS distance to the mesh, against the other
  // (interior) points'.
  size_t border_points = 0;
  double border_rms_units = 0.0;
  double interior_rms_units = 0.0;
  // Colours coded on the grid (ColourCodec::kHeightField): the colour section's bits (in
  // container_bits otherwise), the point layer's part of them, and the encoder's estimate of
  // the colour error per point, (6 Y + Cb + Cr) / 8 weighted, of the coding (against the
  // resampled colours) and of the resampling (the uncoded colours against the input's).
  bool normals_derived = false;  // NormalsMode::kDerived: the file carries derived normals
  bool colour_coded = false;
  size_t colour_bits = 0;
  size_t colour_layer_bits = 0;
  double colour_coding_mse = 0.0;
  double colour_resampling_mse = 0.0;
  std::string geometry_report;  // per-stage times and patch statistics
  std::vector<std::pair<std::string, double>> stage_seconds;
};

// Encodes the POSITION attribute of `input` with the height-field method (other attributes
// are carried over, see above) into a Draco container in `out`.
draco::Status EncodeHeightField(const draco::PointCloud &input,
                                const HeightFieldEncoderOptions &options,
                                draco::EncoderBuffer *out,
                                HeightFieldEncodeReport *report = nullptr);
// The same for a cloud handed over: its position values are freed as soon as the encoder has
// read them into its own copy (12 bytes per point of float positions: dragon 5 MB less at the
// encoder's peak). Null is an error.
draco::Status EncodeHeightField(std::unique_ptr<draco::PointCloud> input,
                                const HeightFieldEncoderOptions &options,
                                draco::EncoderBuffer *out,
                                HeightFieldEncodeReport *report = nullptr);

// The uncoded resampled point set (what the height fields sample before any coding), one
// colour per patch (the paper's patch-layout figures), and a per-patch table: points of the
// source cluster, grid size, masked cells, normal-cone angle.
struct ResampledHeightFields {
  std::unique_ptr<draco::PointCloud> points;  // POSITION + COLOR (uint8 RGB)
  std::string patch_table;
  std::string geometry_report;  // stage times and totals
};
draco::StatusOr<ResampledHeightFields> ResampleHeightFields(
    const draco::PointCloud &input, const HeightFieldEncoderOptions &options);

// Decodes any Draco file: the height-field method and every stock Draco point cloud or mesh
// (a draco::Mesh is returned for meshes).
draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeBuffer(const char *data, size_t size);
// The same on up to `threads` threads (<= 0: all cores, as above) for the height-field
// method's per-patch work; the decoded geometry does not depend on the count.
draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeBuffer(const char *data, size_t size,
                                                                 int threads);

}  // namespace hfdraco

#endif  // HFDRACO_HFDRACO_H_
