#include "hfcore/decoder.h"

#include <algorithm>
#include <atomic>
#include <string>
#include <thread>

#include "hfcore/coding/arithmetic_decoder.h"
#include "hfcore/coding/mask_decoder.h"
#include "hfcore/coding/tarp_interleave.h"
#include "hfcore/parallel.h"

namespace hf {

StatusOr<GeometrySection> ParseGeometrySection(const uint8_t *data, size_t size,
                                               size_t *consumed, int threads) {
  GeometrySection g;
  BitReader reader(data, size);
  HF_RETURN_IF_ERROR(ParseStreamHeader(&reader, &g.stream));
  g.headers.resize(g.stream.num_patches);
  uint64_t total_cells = 0;
  for (PatchHeader &h : g.headers) {
    HF_RETURN_IF_ERROR(ParsePatchHeader(g.stream, &reader, &h));
    total_cells += static_cast<uint64_t>(h.width) * h.height;
    if (total_cells > kMaxTotalCells)
      return CorruptData("geometry section: patch grids exceed " +
                         std::to_string(kMaxTotalCells) + " cells");
  }
  const uint64_t mask_bytes = reader.ReadExpGolomb(10);
  if (!reader.ok()) return CorruptData("geometry section: truncated patch headers");
  const size_t header_bytes = reader.bytes_consumed();
  if (mask_bytes > size - header_bytes) return CorruptData("geometry section: truncated masks");
  // Decoding a mask costs time and memory per cell, not per byte: tie the cells to the bytes.
  if (total_cells > kMaxCellsPerMaskByte * mask_bytes)
    return CorruptData("geometry section: " + std::to_string(total_cells) + " grid cells but " +
                       std::to_string(mask_bytes) + " mask bytes (at most " +
                       std::to_string(kMaxCellsPerMaskByte) + " cells per byte)");
  *consumed = header_bytes + static_cast<size_t>(mask_bytes);
  g.mask_bytes = static_cast<size_t>(mask_bytes);

  ArithmeticDecoder mask_decoder(data + header_bytes, static_cast<size_t>(mask_bytes));
  MaskModels mask_models;
  const size_t count = g.headers.size();
  g.patches.patches.resize(count);
  g.layouts.resize(count);
  // The masks share one arithmetic decoder, so they are decoded in order (task 0). What
  // derives from a mask is its patch's own: the other tasks (and task 0 once the masks are
  // done) build it for each patch whose mask is there, while later masks are decoded. The
  // checks then run in patch order, so the first error is the same as in one pass.
  std::vector<size_t> masked(count, 0);
  std::vector<Status> layout_status(count);
  Status mask_status;
  size_t masks_decoded = 0;  // task 0's, read after the join
  std::atomic<size_t> masks_ready{0};
  std::atomic<bool> masks_stopped{false};
  std::atomic<size_t> next_patch{0};
  auto decode_masks = [&]() {
    for (size_t i = 0; i < count; ++i) {
      const DecodedFrame d = DequantizeFrame(g.stream, g.headers[i]);
      Patch &p = g.patches.patches[i];
      p.frame.origin = d.origin;
      p.frame.u = d.axis_u;
      p.frame.v = d.axis_v;
      p.frame.n = d.normal;
      p.frame.cell_size = d.cell_size;
      p.frame.width = static_cast<int>(d.width);
      p.frame.height = static_cast<int>(d.height);
      StatusOr<std::vector<uint8_t>> mask =
          DecodeMask(p.frame.width, p.frame.height, &mask_decoder, &mask_models);
      if (!mask.ok()) {
        mask_status = mask.status();
        break;
      }
      p.mask = std::move(mask).value();
      masks_decoded = i + 1;
      masks_ready.store(i + 1, std::memory_order_release);
    }
    masks_stopped.store(true, std::memory_order_release);
  };
  auto derive = [&]() {
    for (;;) {
      const size_t i = next_patch.fetch_add(1);
      if (i >= count) return;
      while (masks_ready.load(std::memory_order_acquire) <= i) {
        if (masks_stopped.load(std::memory_order_acquire) &&
            masks_ready.load(std::memory_order_acquire) <= i) {
          return;  // a mask failed before patch i
        }
        std::this_thread::yield();
      }
      Patch &p = g.patches.patches[i];
      p.heights.assign(p.mask.size(), 0.0);
      masked[i] = p.MaskedCount();
      if (masked[i] == 0) continue;
      StatusOr<WaveletLayout> layout =
          MakeWaveletLayout(p.mask, p.frame.width, p.frame.height, g.stream.wavelet,
                            PatchWaveletLevels(g.stream, g.headers[i]));
      if (layout.ok()) {
        g.layouts[i] = std::move(layout).value();
      } else {
        layout_status[i] = layout.status();
      }
    }
  };
  // Deriving costs less than decoding: two helpers keep up.
  const size_t tasks =
      count > 1 ? std::min<size_t>(3, static_cast<size_t>(ResolveThreadCount(threads))) : 1;
  ParallelForRange(tasks, threads, 1, [&](size_t begin, size_t end) {
    for (size_t task = begin; task < end; ++task) {
      if (task == 0) decode_masks();
      derive();
    }
  });
  for (size_t i = 0; i < count; ++i) {
    if (i == masks_decoded) return mask_status;  // the first mask that failed
    if (masked[i] == 0) return CorruptData("geometry section: patch " + std::to_string(i) + " is empty");
    HF_RETURN_IF_ERROR(layout_status[i]);
    g.num_points += masked[i];
  }
  if (!mask_decoder.InsideInterval()) return CorruptData("geometry section: corrupt masks");
  return g;
}

namespace {

// Per patch, in parallel (each writes only its own heights): the inverse transform, in place
// in the coefficients, which become the heights (zeros without passes); first[k] the index of
// patch k's first point (ReconstructPoints's order), first[P] their number.
Status HeightsFromCoefficients(GeometrySection *geometry,
                               std::vector<std::vector<double>> *coefficients,
                               const std::vector<int> &passes, int threads,
                               std::vector<size_t> *first_point) {
  const size_t n = geometry->patches.patches.size();
  if (coefficients->size() != n || passes.size() != n || geometry->layouts.size() != n)
    return InvalidArgument("position section: one coefficient array per patch needed");
  std::vector<Status> status(n);
  std::vector<size_t> &first = *first_point;
  first.assign(n + 1, 0);
  ParallelForRange(n, threads, 4, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      Patch &p = geometry->patches.patches[i];
      std::vector<double> &c = (*coefficients)[i];
      if (c.size() != geometry->layouts[i].coefficient_mask.size()) {
        status[i] = InvalidArgument("position section: coefficients do not match patch " +
                                    std::to_string(i) + "'s layout");
        continue;
      }
      if (passes[i] > 0) status[i] = InverseWavelet(geometry->layouts[i], &c);
      p.heights = std::move(c);
      first[i + 1] = p.MaskedCount();
    }
  });
  for (size_t i = 0; i < n; ++i) {
    HF_RETURN_IF_ERROR(status[i]);
    first[i + 1] += first[i];
  }
  return Status::Ok();
}

// DecodePositionSection up to the points: the heights of every patch, and first[k] the index
// of patch k's first point (first[P] = their number).
Status DecodeHeights(GeometrySection *geometry, const uint8_t *data, size_t size,
                     size_t *consumed, PositionDecodeInfo *info, int threads,
                     std::vector<size_t> *first_point) {
  BitReader reader(data, size);
  const size_t n = geometry->headers.size();
  PositionHeader header;
  HF_RETURN_IF_ERROR(ParsePositionHeader(geometry->stream, static_cast<uint32_t>(n), &reader,
                                         &header));
  const size_t header_bytes = reader.bytes_consumed();
  const size_t present = size - header_bytes;
  const size_t declared = header.stream_bytes;
  std::vector<const WaveletLayout *> layouts(n);
  std::vector<TarpPlan> plans(n);
  for (size_t i = 0; i < n; ++i) {
    layouts[i] = &geometry->layouts[i];
    plans[i].passes = static_cast<int>(header.patches[i].passes);
    plans[i].max_exponent = header.patches[i].max_exponent;
  }
  // Every pass scans its whole grid: tie the work to the bytes (syntax.h).
  const uint64_t cell_passes = TarpCellPasses(layouts, plans);
  const uint64_t budget = kMaxCellPassesPerByte * (geometry->mask_bytes + std::min(present, declared));
  if (present >= declared && cell_passes > budget) {
    return CorruptData("position section: " + std::to_string(cell_passes) +
                       " cell passes for " + std::to_string(geometry->mask_bytes + declared) +
                       " bytes (at most " + std::to_string(kMaxCellPassesPerByte) + " per byte)");
  }
  // The coefficients are decoded into the heights' memory (no second copy while the tarp
  // states are alive, the peak of the decoder's memory), transformed there and given back.
  std::vector<std::vector<double>> buffers(n);
  for (size_t i = 0; i < n; ++i) buffers[i] = std::move(geometry->patches.patches[i].heights);
  HF_ASSIGN_OR_RETURN(InterleavedTarpDecoding decoded,
                      DecodeInterleavedTarp(layouts, plans, geometry->stream.height_min_exponent,
                                            data + header_bytes, present, declared, budget,
                                            threads, &buffers));
  HF_RETURN_IF_ERROR(
      HeightsFromCoefficients(geometry, &decoded.coefficients, decoded.passes, threads,
                              first_point));
  if (info != nullptr) {
    info->truncated = present < declared;
    info->units_planned = decoded.units_planned;
    info->units_decoded = decoded.units_decoded;
    info->passes = std::move(decoded.passes);
  }
  *consumed = header_bytes + std::min(present, declared);
  return Status::Ok();
}

// Calls write(point index, point) for every point (ReconstructPoints's order), patches in
// parallel.
template <typename Write>
void WritePoints(const GeometrySection &geometry, const std::vector<size_t> &first, int threads,
                 Write write) {
  ParallelForRange(geometry.patches.patches.size(), threads, 4, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      const Patch &patch = geometry.patches.patches[k];
      const PatchFrame &f = patch.frame;
      size_t out = first[k];
      for (int j = 0; j < f.height; ++j) {
        const size_t row = f.CellIndex(0, j);
        for (int i = 0; i < f.width; ++i) {
          if (patch.mask[row + i]) write(out++, f.PointAt(i, j, patch.heights[row + i]));
        }
      }
    }
  });
}

}  // namespace

StatusOr<PointList> DecodePositionSection(GeometrySection *geometry, const uint8_t *data,
                                          size_t size, size_t *consumed,
                                          PositionDecodeInfo *info, int threads) {
  std::vector<size_t> first;
  HF_RETURN_IF_ERROR(DecodeHeights(geometry, data, size, consumed, info, threads, &first));
  PointList points(first.back());
  WritePoints(*geometry, first, threads, [&](size_t i, const Vec3 &p) { points[i] = p; });
  return points;
}

StatusOr<PointList> PointsFromCoefficients(GeometrySection *geometry,
                                           std::vector<std::vector<double>> coefficients,
                                           const std::vector<int> &passes, int threads) {
  std::vector<size_t> first;
  HF_RETURN_IF_ERROR(HeightsFromCoefficients(geometry, &coefficients, passes, threads, &first));
  PointList points(first.back());
  WritePoints(*geometry, first, threads, [&](size_t i, const Vec3 &p) { points[i] = p; });
  return points;
}

Status DecodePositionSectionToFloats(GeometrySection *geometry, const uint8_t *data, size_t size,
                                     size_t *consumed, float *xyz, size_t max_points,
                                     size_t *points, PositionDecodeInfo *info, int threads) {
  std::vector<size_t> first;
  HF_RETURN_IF_ERROR(DecodeHeights(geometry, data, size, consumed, info, threads, &first));
  if (first.back() > max_points)
    return InvalidArgument("DecodePositionSectionToFloats: more points than room for them");
  *points = first.back();
  WritePoints(*geometry, first, threads, [&](size_t i, const Vec3 &p) {
    for (int c = 0; c < 3; ++c) xyz[3 * i + c] = static_cast<float>(p[c]);
  });
  return Status::Ok();
}

}  // namespace hf
