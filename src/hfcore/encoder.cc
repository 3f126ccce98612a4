#include "hfcore/encoder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "hfcore/coding/arithmetic_encoder.h"
#include "hfcore/coding/mask_encoder.h"
#include "hfcore/coding/rate_allocation.h"
#include "hfcore/coding/tarp_interleave.h"
#include "hfcore/geometry/mls.h"
#include "hfcore/parallel.h"

namespace hf {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// A patch's share of the per-patch work (transform, tarp): its grid cells.
size_t PatchCells(const PreparedHeightField &field, size_t patch) {
  return field.patches.patches[patch].mask.size();
}

PatchFrame ToPatchFrame(const DecodedFrame &d) {
  PatchFrame f;
  f.origin = d.origin;
  f.u = d.axis_u;
  f.v = d.axis_v;
  f.n = d.normal;
  f.cell_size = d.cell_size;
  f.width = static_cast<int>(d.width);
  f.height = static_cast<int>(d.height);
  return f;
}

// The quantized frame nearest to `frame` whose grid still covers the rectangle `frame`'s grid
// covers. Rounding the origin shifts the grid in its plane by up to q*sqrt(3)/2 (q the origin
// quantum) and rounding the rotation turns it: at the coarse precisions of low rates that is a
// cell or more, and points beyond the grid would be lost (or breed gap patches). So the corner
// is moved back by the largest shift before it is rounded and the grid grows to cover the
// original corners; the extra cells stay out of the mask. Off the plane the shift is a height
// offset the wavelet's lowest band codes.
Status QuantizeCoveringFrame(const StreamHeader &s, const PatchFrame &frame, PatchHeader *out) {
  HF_RETURN_IF_ERROR(QuantizeFrame(s, frame.origin, frame.u, frame.v, frame.n, frame.cell_size,
                                   static_cast<uint32_t>(frame.width),
                                   static_cast<uint32_t>(frame.height), out));
  const PatchFrame turned = ToPatchFrame(DequantizeFrame(s, *out));
  // The original corners in the turned grid's coordinates (cells), from its unrounded corner.
  PatchFrame unrounded = turned;
  unrounded.origin = frame.origin;
  double a_min = 0, a_max = 0, b_min = 0, b_max = 0;
  bool first = true;
  for (int j = 0; j <= 1; ++j) {
    for (int i = 0; i <= 1; ++i) {
      const Vec3 corner = frame.origin + (i * frame.width * frame.cell_size) * frame.u +
                          (j * frame.height * frame.cell_size) * frame.v;
      const Vec2 ab = unrounded.GridCoordinates(corner);
      a_min = first ? ab.x() : std::min(a_min, ab.x());
      a_max = first ? ab.x() : std::max(a_max, ab.x());
      b_min = first ? ab.y() : std::min(b_min, ab.y());
      b_max = first ? ab.y() : std::max(b_max, ab.y());
      first = false;
    }
  }
  const double slack = 0.5 * std::sqrt(3.0) * std::ldexp(1.0, s.origin_exponent) / turned.cell_size;
  // Fine precisions move the grid by far less than a cell: the plain rounding stays (a grid
  // grown by a cell there only adds border cells that overlap the neighbours').
  const double worst_shift = slack + std::max({-a_min, -b_min, a_max - frame.width,
                                               b_max - frame.height, 0.0});
  if (worst_shift < 0.25) return Status::Ok();
  const Vec3 target = frame.origin + ((a_min - slack) * turned.cell_size) * turned.u +
                      ((b_min - slack) * turned.cell_size) * turned.v;
  HF_RETURN_IF_ERROR(QuantizeFrame(s, target, frame.u, frame.v, frame.n, frame.cell_size,
                                   static_cast<uint32_t>(frame.width),
                                   static_cast<uint32_t>(frame.height), out));
  const PatchFrame moved = ToPatchFrame(DequantizeFrame(s, *out));
  const Vec2 low = moved.GridCoordinates(frame.origin + (a_min * turned.cell_size) * turned.u +
                                         (b_min * turned.cell_size) * turned.v);
  // Same rotation and cell size, so the corners are where they were, shifted by `low`.
  const double width = std::ceil(low.x() + (a_max - a_min) - 1e-9);
  const double height = std::ceil(low.y() + (b_max - b_min) - 1e-9);
  out->width = static_cast<uint32_t>(
      std::max(1.0, std::min(static_cast<double>(kMaxGridSide), std::max(width, 1.0 * frame.width))));
  out->height = static_cast<uint32_t>(
      std::max(1.0, std::min(static_cast<double>(kMaxGridSide), std::max(height, 1.0 * frame.height))));
  return Status::Ok();
}

bool SameFrame(const PatchFrame &a, const PatchFrame &b) {
  return a.origin == b.origin && a.u == b.u && a.v == b.v && a.cell_size == b.cell_size &&
         a.width == b.width && a.height == b.height;
}

// Global quantization settings from the input's bounding box: origins (grid corners, which
// may lie outside the box) are coded over a box three times as large.
Status MakeStreamHeader(const PointList &points, const CodecOptions &options, StreamHeader *s) {
  const BoundingBox box = ComputeBoundingBox(points);
  const Vec3 extent = box.max - box.min;
  const double span = 3.0 * std::max(extent.maxCoeff(), 1e-30);
  if (options.origin_bits < 8 || options.origin_bits > 31 || options.rotation_bits < 8 ||
      options.rotation_bits > 24)
    return InvalidArgument("origin bits must be in 8..31 and rotation bits in 8..24");
  if (options.cell_mantissa_bits < 0 || options.cell_mantissa_bits > kMaxCellMantissaBits)
    return InvalidArgument("cell mantissa bits must be in 0.." +
                           std::to_string(kMaxCellMantissaBits));
  if (options.wavelet_levels < 0 || options.wavelet_levels > kMaxWaveletLevels)
    return InvalidArgument("wavelet levels must be in 0.." + std::to_string(kMaxWaveletLevels));
  if (!(options.finest_threshold > 0.0) || options.finest_threshold > 1.0)
    return InvalidArgument("finest threshold must be in (0, 1]");
  s->wavelet = options.wavelet;
  s->wavelet_levels = static_cast<uint8_t>(options.wavelet_levels);
  s->origin_bits = static_cast<uint8_t>(options.origin_bits);
  s->rotation_bits = static_cast<uint8_t>(options.rotation_bits);
  s->cell_mantissa_bits = static_cast<uint8_t>(options.cell_mantissa_bits);
  // Quantum 2^e with span / 2^e < 2^origin_bits.
  const int exponent =
      static_cast<int>(std::ceil(std::log2(span))) - options.origin_bits + 1;
  if (exponent < -128 || exponent > 127) return InvalidArgument("coordinate range not codable");
  s->origin_exponent = static_cast<int8_t>(exponent);
  for (int i = 0; i < 3; ++i) {
    // Corner one extent below the box, rounded down to a float so that it is exact.
    const double corner = box.min[i] - (span / 3.0);
    float f = static_cast<float>(corner);
    if (static_cast<double>(f) > corner) f = std::nextafter(f, -INFINITY);
    if (!std::isfinite(f)) return InvalidArgument("coordinate range not codable");
    s->box_min[i] = f;
  }
  const double diagonal = box.diagonal();
  const int min_exponent =
      static_cast<int>(std::floor(std::log2(std::max(diagonal, 1e-30) * options.finest_threshold)));
  if (min_exponent < -127 || min_exponent > 100) return InvalidArgument("coordinate range not codable");
  s->height_min_exponent = static_cast<int8_t>(min_exponent);
  return Status::Ok();
}

// See CodecOptions::precompensation_iterations.
void PrecompensateSmoothing(const MlsOptions &mls_options, int threads, PatchSet *set) {
  std::vector<uint32_t> patch_of_point;
  const PointList points = ReconstructPoints(*set, &patch_of_point);
  // Cell index of every point, in ReconstructPoints order.
  std::vector<size_t> cell_of_point;
  cell_of_point.reserve(points.size());
  for (const Patch &p : set->patches)
    for (size_t c = 0; c < p.mask.size(); ++c)
      if (p.mask[c]) cell_of_point.push_back(c);
  MlsOptions options = mls_options;
  options.threads = threads;
  const MlsSurface surface(points, options);
  std::vector<double> delta(points.size(), 0.0);
  ParallelFor(points.size(), threads, [&](size_t k) {
    const MlsProjection proj = surface.Project(points[k]);
    if (!proj.ok) return;
    const Patch &patch = set->patches[patch_of_point[k]];
    const double along = proj.normal.dot(patch.frame.n);
    if (std::abs(along) < 0.3) return;  // grazing: the height barely moves the surface
    const double offset = (proj.point - points[k]).dot(proj.normal);
    const double step = -offset / along;
    const double limit = 0.5 * patch.frame.cell_size;
    delta[k] = std::max(-limit, std::min(limit, step));
  });
  for (size_t k = 0; k < points.size(); ++k)
    set->patches[patch_of_point[k]].heights[cell_of_point[k]] += delta[k];
}

}  // namespace

namespace {

// A patch's wavelet layout and transform at `levels`.
Status Transform(const StreamHeader &stream, const Patch &p, int levels, WaveletLayout *layout,
                 std::vector<double> *coefficients) {
  HF_ASSIGN_OR_RETURN(*layout, MakeWaveletLayout(p.mask, p.frame.width, p.frame.height,
                                                 stream.wavelet, levels));
  *coefficients = p.heights;
  return ForwardWavelet(*layout, coefficients);
}

// A patch's wavelet transform at `levels` and its full embedded stream.
Status TransformAndEncode(const StreamHeader &stream, const Patch &p, int levels,
                          WaveletLayout *layout, std::vector<double> *coefficients,
                          TarpEncoding *encoding, double *wavelet_seconds, double *tarp_seconds) {
  auto ts = std::chrono::steady_clock::now();
  HF_RETURN_IF_ERROR(Transform(stream, p, levels, layout, coefficients));
  *wavelet_seconds = Seconds(ts);
  ts = std::chrono::steady_clock::now();
  HF_ASSIGN_OR_RETURN(*encoding, EncodeTarp(*layout, *coefficients, stream.height_min_exponent));
  *tarp_seconds = Seconds(ts);
  if (encoding->num_passes > 0 && (encoding->max_exponent > 127 ||
                                   encoding->max_exponent - stream.height_min_exponent >= kMaxBitplanes))
    return InvalidArgument("heights too large for the bit-plane range");
  return Status::Ok();
}

// Stream header, patch headers and masks of `out`'s patches into out->geometry_section.
Status WriteGeometrySection(PreparedHeightField *prepared) {
  PreparedHeightField &out = *prepared;
  out.stream.num_patches = static_cast<uint32_t>(out.patches.patches.size());
  uint64_t total_cells = 0;
  for (const Patch &p : out.patches.patches) total_cells += p.frame.cell_count();
  if (total_cells > kMaxTotalCells) return InvalidArgument("patch grids too large to code");

  // Masks: one adaptive arithmetic-coded stream for all patches.
  auto t0 = std::chrono::steady_clock::now();
  ArithmeticEncoder mask_coder;
  MaskModels mask_models;
  for (const Patch &p : out.patches.patches)
    HF_RETURN_IF_ERROR(EncodeMask(p.mask, p.frame.width, p.frame.height, &mask_coder, &mask_models));
  std::vector<uint8_t> mask_stream = mask_coder.Finish();
  // The decoder's cap on cells per mask byte (syntax.h): zeros past the end are implied anyway.
  if (mask_stream.size() < MinMaskBytes(total_cells)) mask_stream.resize(MinMaskBytes(total_cells), 0);
  out.mask_seconds = Seconds(t0);

  // Cell exponents are coded from the median one (one bit where they equal it).
  if (!out.headers.empty()) {
    std::vector<int> exponents;
    for (const PatchHeader &h : out.headers) exponents.push_back(h.cell_exponent);
    std::nth_element(exponents.begin(), exponents.begin() + exponents.size() / 2, exponents.end());
    out.stream.cell_exponent_base = static_cast<int8_t>(exponents[exponents.size() / 2]);
  }
  FitOriginRanges(out.headers, &out.stream);
  BitWriter header;
  WriteStreamHeader(out.stream, &header);
  out.stream_header_bits = header.bit_count();
  for (const PatchHeader &h : out.headers) WritePatchHeader(out.stream, h, &header);
  out.patch_header_bits = header.bit_count() - out.stream_header_bits;
  header.WriteExpGolomb(mask_stream.size(), 10);
  out.stream_header_bits = header.bytes().size() * 8 - out.patch_header_bits;
  out.geometry_section = header.bytes();
  out.geometry_section.insert(out.geometry_section.end(), mask_stream.begin(), mask_stream.end());
  out.mask_bits = mask_stream.size() * 8;
  return Status::Ok();
}

}  // namespace

double PatchSideBits(const PreparedHeightField &prepared, size_t patch) {
  BitWriter header;
  WritePatchHeader(prepared.stream, prepared.headers[patch], &header);
  const Patch &p = prepared.patches.patches[patch];
  ArithmeticEncoder coder;
  // Fresh models: the mask on its own. In the stream the models carry over from the patches
  // before, which usually code it in a few bits less than this.
  MaskModels models;
  if (!EncodeMask(p.mask, p.frame.width, p.frame.height, &coder, &models).ok()) return INFINITY;
  return static_cast<double>(header.bit_count() + 8 * coder.Finish().size());
}

StatusOr<PreparedHeightField> DropPatches(const PreparedHeightField &prepared,
                                          const std::vector<uint8_t> &drop) {
  const size_t n = prepared.patches.patches.size();
  if (drop.size() != n) return InternalError("DropPatches: one flag per patch needed");
  PreparedHeightField out;
  out.stream = prepared.stream;
  out.geometry_report = prepared.geometry_report;
  out.input_points = prepared.input_points;
  out.bbox_diagonal = prepared.bbox_diagonal;
  out.wavelet_seconds = prepared.wavelet_seconds;
  out.tarp_seconds = prepared.tarp_seconds;
  out.precompensation_seconds = prepared.precompensation_seconds;
  out.threads = prepared.threads;
  for (size_t i = 0; i < n; ++i) {
    if (drop[i]) continue;
    out.headers.push_back(prepared.headers[i]);
    out.patches.patches.push_back(prepared.patches.patches[i]);
    out.layouts.push_back(prepared.layouts[i]);
    out.encodings.push_back(prepared.encodings[i]);
    out.coefficients.push_back(prepared.coefficients[i]);
  }
  out.resampled_points = out.patches.MaskedCount();
  HF_RETURN_IF_ERROR(WriteGeometrySection(&out));
  return out;
}

StatusOr<PreparedHeightField> ChooseWaveletLevels(const PreparedHeightField &prepared,
                                                  double lambda, int threads, size_t *changed) {
  *changed = 0;
  PreparedHeightField out = prepared;
  const size_t n = prepared.patches.patches.size();
  if (prepared.stream.version < kFirstVersionWithPatchLevels || !(lambda > 0) || n == 0)
    return out;
  const int max_levels = prepared.stream.wavelet_levels;
  // Cheapest point of an embedded stream at lambda.
  auto cost = [lambda](const TarpEncoding &e) {
    double best = std::numeric_limits<double>::infinity();
    for (const TarpTruncationPoint &t : e.points)
      best = std::min(best, 8.0 * static_cast<double>(t.bytes) + lambda * t.distortion);
    return best;
  };
  // ue(0) of the levels left out: 1 bit for none, 3 for one or two, 5 for three to six.
  auto level_bits = [](int fewer) {
    int bits = 1;
    for (int v = fewer + 1; v > 1; v >>= 1) bits += 2;
    return static_cast<double>(bits);
  };
  std::vector<int> chosen(n, max_levels);
  std::vector<double> saving(n, 0.0);
  std::vector<Status> statuses(n);
  std::vector<WaveletLayout> layouts(n);
  std::vector<std::vector<double>> coefficients(n);
  std::vector<TarpEncoding> encodings(n);
  const auto cells = [&](size_t i) { return PatchCells(prepared, i); };
  ParallelForLargestFirst(n, threads, cells, [&](size_t i) {
    const Patch &p = prepared.patches.patches[i];
    const int effective = EffectiveWaveletLevels(p.frame.width, p.frame.height, max_levels);
    const double base = cost(prepared.encodings[i]) + level_bits(0);
    double best = base;
    for (int levels = effective - 1; levels >= 1; --levels) {
      WaveletLayout layout;
      std::vector<double> c;
      TarpEncoding e;
      double unused_wavelet = 0, unused_tarp = 0;
      statuses[i] = TransformAndEncode(prepared.stream, p, levels, &layout, &c, &e,
                                       &unused_wavelet, &unused_tarp);
      if (!statuses[i].ok()) return;
      const double here = cost(e) + level_bits(max_levels - levels);
      if (here < best) {
        best = here;
        chosen[i] = levels;
        layouts[i] = std::move(layout);
        coefficients[i] = std::move(c);
        encodings[i] = std::move(e);
      }
    }
    saving[i] = base - best;
  });
  for (const Status &st : statuses) HF_RETURN_IF_ERROR(st);
  // Worth it only if the savings pay for the one bit per patch that names the levels.
  double total_saving = 0;
  for (size_t i = 0; i < n; ++i) total_saving += saving[i];
  if (total_saving <= static_cast<double>(n)) return out;
  out.stream.per_patch_levels = true;
  for (size_t i = 0; i < n; ++i) {
    out.headers[i].wavelet_levels = static_cast<uint8_t>(chosen[i]);
    if (chosen[i] == max_levels) continue;
    out.layouts[i] = std::move(layouts[i]);
    out.coefficients[i] = std::move(coefficients[i]);
    out.encodings[i] = std::move(encodings[i]);
    ++*changed;
  }
  HF_RETURN_IF_ERROR(WriteGeometrySection(&out));
  return out;
}

StatusOr<PreparedHeightField> PrepareHeightField(const PointList &points,
                                                 const PointList *normals,
                                                 const CodecOptions &options) {
  PreparedHeightField out;
  out.input_points = points.size();
  out.threads = options.geometry.threads;
  if (points.empty()) return InvalidArgument("the point cloud is empty");
  for (const Vec3 &p : points)
    if (!p.allFinite()) return InvalidArgument("the point cloud has non-finite coordinates");
  HF_RETURN_IF_ERROR(MakeStreamHeader(points, options, &out.stream));
  out.bbox_diagonal = ComputeBoundingBox(points).diagonal();

  // Geometry: the resampler works on the frames the decoder will see (quantized).
  HeightFieldOptions geometry = options.geometry;
  std::vector<PatchHeader> candidate_headers;
  std::vector<PatchFrame> candidate_frames;
  Status quantize_status;
  geometry.adjust_frame = [&](size_t patch, const PatchFrame &frame) {
    PatchHeader h;
    const Status st = QuantizeCoveringFrame(out.stream, frame, &h);
    if (!st.ok()) {
      if (quantize_status.ok()) quantize_status = st;
      return frame;
    }
    const PatchFrame q = ToPatchFrame(DequantizeFrame(out.stream, h));
    if (candidate_headers.size() <= patch) {
      candidate_headers.resize(patch + 1);
      candidate_frames.resize(patch + 1);
    }
    candidate_headers[patch] = h;
    candidate_frames[patch] = q;
    return q;
  };
  HF_ASSIGN_OR_RETURN(HeightFieldResult built, BuildHeightFields(points, normals, geometry));
  HF_RETURN_IF_ERROR(quantize_status);
  out.geometry_report = built.report;
  out.patches = std::move(built.patches);
  out.resampled_points = out.patches.MaskedCount();
  {
    const auto start = std::chrono::steady_clock::now();
    for (int it = 0; it < options.precompensation_iterations; ++it)
      PrecompensateSmoothing(options.geometry.mls, options.geometry.threads, &out.patches);
    out.precompensation_seconds = Seconds(start);
  }
  if (out.patches.patches.size() > kMaxPatches) return InvalidArgument("too many patches");

  // The builder drops clusters whose cells were all rejected; cluster_index names the frame.
  for (const Patch &patch : out.patches.patches) {
    if (patch.cluster_index >= candidate_headers.size() ||
        !SameFrame(candidate_frames[patch.cluster_index], patch.frame))
      return InternalError("resampled patch does not match its quantized frame");
    out.headers.push_back(candidate_headers[patch.cluster_index]);
    out.headers.back().wavelet_levels = out.stream.wavelet_levels;
  }
  HF_RETURN_IF_ERROR(WriteGeometrySection(&out));

  // Wavelet transform and full embedded stream per patch (independent: in parallel).
  const size_t n = out.patches.patches.size();
  out.layouts.resize(n);
  out.encodings.resize(n);
  out.coefficients.resize(n);
  std::vector<Status> statuses(n);
  std::vector<double> wavelet_time(n, 0.0), tarp_time(n, 0.0);
  ParallelForLargestFirst(n, options.geometry.threads, [&](size_t i) { return PatchCells(out, i); },
                          [&](size_t i) {
    statuses[i] = TransformAndEncode(out.stream, out.patches.patches[i],
                                     PatchWaveletLevels(out.stream, out.headers[i]),
                                     &out.layouts[i], &out.coefficients[i], &out.encodings[i],
                                     &wavelet_time[i], &tarp_time[i]);
  });
  for (const Status &st : statuses) HF_RETURN_IF_ERROR(st);
  for (size_t i = 0; i < n; ++i) {
    out.wavelet_seconds += wavelet_time[i];
    out.tarp_seconds += tarp_time[i];
  }
  return out;
}

void ReleaseTransforms(PreparedHeightField *prepared) {
  std::vector<WaveletLayout>().swap(prepared->layouts);
  std::vector<std::vector<double>>().swap(prepared->coefficients);
}

Status RestoreTransforms(PreparedHeightField *prepared, int threads) {
  PreparedHeightField &p = *prepared;
  const size_t n = p.patches.patches.size();
  if (p.layouts.size() == n && p.coefficients.size() == n) return Status::Ok();
  if (p.headers.size() != n) return InternalError("RestoreTransforms: headers do not match");
  p.layouts.resize(n);
  p.coefficients.resize(n);
  std::vector<Status> statuses(n);
  ParallelForLargestFirst(n, threads, [&](size_t i) { return PatchCells(p, i); }, [&](size_t i) {
    statuses[i] = Transform(p.stream, p.patches.patches[i], PatchWaveletLevels(p.stream, p.headers[i]),
                            &p.layouts[i], &p.coefficients[i]);
  });
  for (const Status &st : statuses) HF_RETURN_IF_ERROR(st);
  return Status::Ok();
}

StatusOr<PositionSection> AssemblePositionSection(const PreparedHeightField &prepared,
                                                  const std::vector<size_t> &chosen_points,
                                                  TarpSymbolCache *symbols) {
  const size_t n = prepared.encodings.size();
  if (chosen_points.size() != n || prepared.layouts.size() != n || prepared.coefficients.size() != n)
    return InternalError("AssemblePositionSection: one point per patch needed");
  PositionSection section;
  PositionHeader position;
  position.patches.resize(n);
  std::vector<const WaveletLayout *> layouts(n);
  std::vector<const std::vector<double> *> coefficients(n);
  std::vector<TarpPlan> plans(n);
  for (size_t i = 0; i < n; ++i) {
    const TarpEncoding &e = prepared.encodings[i];
    if (chosen_points[i] >= e.points.size())
      return InternalError("AssemblePositionSection: no such truncation point");
    const TarpTruncationPoint &point = e.points[chosen_points[i]];
    WaveletStreamHeader &ws = position.patches[i];
    ws.passes = static_cast<uint32_t>(point.passes);
    ws.max_exponent =
        static_cast<int8_t>(ws.passes ? e.max_exponent : prepared.stream.height_min_exponent);
    section.distortion += point.distortion;
    layouts[i] = &prepared.layouts[i];
    coefficients[i] = &prepared.coefficients[i];
    plans[i] = {e.max_exponent, point.passes};
  }
  HF_ASSIGN_OR_RETURN(std::vector<uint8_t> stream,
                      EncodeInterleavedTarp(layouts, coefficients, plans,
                                            prepared.stream.height_min_exponent, prepared.threads,
                                            symbols));
  // The decoder's cap on cell passes per byte (syntax.h); zeros past the end are implied.
  const uint64_t min_bytes =
      MinPositionStreamBytes(TarpCellPasses(layouts, plans), prepared.mask_bits / 8);
  if (stream.size() < min_bytes) stream.resize(min_bytes, 0);
  position.stream_bytes = static_cast<uint32_t>(stream.size());
  BitWriter header;
  WritePositionHeader(prepared.stream, position, &header);
  section.streams = std::move(position.patches);
  section.bytes = header.bytes();
  section.stream_header_bits = section.bytes.size() * 8;
  section.wavelet_bytes = stream.size();
  section.bytes.insert(section.bytes.end(), stream.begin(), stream.end());
  return section;
}

StatusOr<PointList> ReconstructPositionSection(const PreparedHeightField &prepared,
                                               const PositionSection &section,
                                               GeometrySection *geometry, size_t *consumed,
                                               int threads) {
  const size_t n = prepared.patches.patches.size();
  if (section.streams.size() != n || prepared.layouts.size() != n ||
      prepared.coefficients.size() != n || geometry->layouts.size() != n)
    return InternalError("ReconstructPositionSection: the section is not the field's");
  std::vector<std::vector<double>> coefficients(n);
  std::vector<int> passes(n);
  for (size_t i = 0; i < n; ++i) {
    passes[i] = static_cast<int>(section.streams[i].passes);
    // The decoder's layouts, made from the same masks and levels: the same coefficients.
    if (geometry->layouts[i].coefficient_mask != prepared.layouts[i].coefficient_mask)
      return InternalError("ReconstructPositionSection: patch layouts differ");
    // TarpReconstruction gives zeros for coefficients that do not fit their layout.
    if (prepared.coefficients[i].size() != prepared.layouts[i].coefficient_mask.size())
      return InternalError("ReconstructPositionSection: a patch's coefficients do not fit its layout");
    coefficients[i] = std::move(geometry->patches.patches[i].heights);  // its memory
  }
  ParallelForRange(n, threads, 4, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      TarpPlan plan{section.streams[i].max_exponent, passes[i]};
      TarpReconstruction(prepared.layouts[i], prepared.coefficients[i], plan, &coefficients[i]);
    }
  });
  *consumed = section.bytes.size();
  return PointsFromCoefficients(geometry, std::move(coefficients), passes, threads);
}

StatusOr<PositionSection> AllocatePositions(const PreparedHeightField &prepared,
                                            const RateTarget &target) {
  const size_t n = prepared.encodings.size();
  std::vector<PatchRateDistortion> curves(n);
  for (size_t i = 0; i < n; ++i) {
    for (const TarpTruncationPoint &p : prepared.encodings[i].points)
      curves[i].points.push_back(RatePoint{p.passes ? p.bytes : 0, p.distortion});
  }
  auto chosen_from = [&](const RateAllocation &a) {
    std::vector<size_t> chosen(n);
    for (size_t i = 0; i < n; ++i) chosen[i] = a.chosen[i];
    return chosen;
  };
  switch (target.kind) {
    case RateTarget::Kind::kLossless: {
      std::vector<size_t> chosen(n);
      for (size_t i = 0; i < n; ++i) chosen[i] = prepared.encodings[i].points.size() - 1;
      return AssemblePositionSection(prepared, chosen);
    }
    case RateTarget::Kind::kMeanSquaredError: {
      if (!(target.value >= 0.0)) return InvalidArgument("target error must be >= 0");
      HF_ASSIGN_OR_RETURN(RateAllocation a,
                          AllocateForDistortion(curves, target.value * static_cast<double>(
                                                                          prepared.resampled_points)));
      HF_ASSIGN_OR_RETURN(PositionSection s, AssemblePositionSection(prepared, chosen_from(a)));
      s.target_met = a.target_met;
      s.lambda = a.lambda;
      return s;
    }
    case RateTarget::Kind::kSectionBytes: {
      if (!(target.value >= 0.0)) return InvalidArgument("target size must be >= 0");
      // The curves hold each patch's separate truncation lengths; the one interleaved stream
      // and the headers cost a little less or more. Correct the allocation budget by the
      // measured difference, within the bracket of budgets known to fit and to overshoot so
      // that the steps cannot oscillate, and keep the largest section that fits.
      const double tolerance = std::max(1.0, 0.002 * target.value);
      // A known overhead aims a tenth of the tolerance below the target: the overhead varies
      // by a few bytes between budgets (dragon at 2 bpp: 442-447 bytes for 400 patches).
      double budget =
          target.overhead_hint >= 0.0
              ? std::max(0.0, 8.0 * (target.value - target.overhead_hint - 0.1 * tolerance))
              : std::max(0.0, 8.0 * (target.value - 2.0) - 8.0 * static_cast<double>(n));
      double fits_budget = -1.0, over_budget = INFINITY;
      PositionSection best_fit, smallest;
      bool have_fit = false, have_smallest = false;
      int attempts = 0;
      // The attempts code mostly the same passes: each scans only those the earlier did not.
      TarpSymbolCache symbols;
      for (int attempt = 0; attempt < 10; ++attempt) {
        ++attempts;
        HF_ASSIGN_OR_RETURN(RateAllocation a, AllocateForRate(curves, budget));
        // Every pass of every patch chosen: a larger budget buys nothing, and each further
        // attempt would encode the same stream again (a 2 M-point surface at 2 bpp: 45 whole
        // streams per encode, a quarter of its time, single-threaded).
        bool saturated = true;
        for (size_t i = 0; i < n; ++i)
          saturated = saturated && a.chosen[i] + 1 >= prepared.encodings[i].points.size();
        // A saturated attempt that fits is the last, and one of every pass is the largest: its
        // symbols are not kept (the 8 M-point sphere at 2 bpp codes every pass in one attempt;
        // kept, they were 21 bytes per input point at the encoder's peak).
        HF_ASSIGN_OR_RETURN(PositionSection s, AssemblePositionSection(prepared, chosen_from(a),
                                                                       saturated ? nullptr : &symbols));
        s.lambda = a.lambda;
        const double size = static_cast<double>(s.bytes.size());
        s.overhead_bytes = size - budget / 8.0;
        if (size <= target.value) {
          fits_budget = std::max(fits_budget, budget);
          const bool done = target.value - size <= tolerance || saturated;
          if (!have_fit || s.bytes.size() > best_fit.bytes.size()) best_fit = std::move(s);
          have_fit = true;
          if (done) break;
        } else {
          over_budget = std::min(over_budget, budget);
          const bool cheapest = !a.target_met;
          if (!have_smallest || s.bytes.size() < smallest.bytes.size()) smallest = std::move(s);
          have_smallest = true;
          if (cheapest) break;  // even the cheapest points do not fit
        }
        double next = std::max(0.0, budget + 8.0 * (target.value - size));
        if (fits_budget >= 0.0 && over_budget < INFINITY &&
            (next <= fits_budget || next >= over_budget)) {
          next = 0.5 * (fits_budget + over_budget);
        }
        if (std::abs(next - budget) < 4.0) break;
        budget = next;
      }
      if (have_fit) {
        best_fit.target_met = true;
        best_fit.stream_encodes = attempts;
        return best_fit;
      }
      smallest.target_met = false;
      smallest.stream_encodes = attempts;
      return smallest;
    }
  }
  return InternalError("unknown rate target");
}

}  // namespace hf
