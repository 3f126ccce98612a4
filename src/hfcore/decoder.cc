#include "hfcore/decoder.h"

#include <string>

#include "hfcore/coding/arithmetic_decoder.h"
#include "hfcore/coding/mask_decoder.h"
#include "hfcore/coding/tarp_interleave.h"

namespace hf {

StatusOr<GeometrySection> ParseGeometrySection(const uint8_t *data, size_t size,
                                               size_t *consumed) {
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
  g.patches.patches.resize(g.headers.size());
  g.layouts.resize(g.headers.size());
  for (size_t i = 0; i < g.headers.size(); ++i) {
    const DecodedFrame d = DequantizeFrame(g.stream, g.headers[i]);
    Patch &p = g.patches.patches[i];
    p.frame.origin = d.origin;
    p.frame.u = d.axis_u;
    p.frame.v = d.axis_v;
    p.frame.n = d.normal;
    p.frame.cell_size = d.cell_size;
    p.frame.width = static_cast<int>(d.width);
    p.frame.height = static_cast<int>(d.height);
    HF_ASSIGN_OR_RETURN(p.mask, DecodeMask(p.frame.width, p.frame.height, &mask_decoder, &mask_models));
    p.heights.assign(p.mask.size(), 0.0);
    const size_t masked = p.MaskedCount();
    if (masked == 0) return CorruptData("geometry section: patch " + std::to_string(i) + " is empty");
    g.num_points += masked;
    HF_ASSIGN_OR_RETURN(g.layouts[i], MakeWaveletLayout(p.mask, p.frame.width, p.frame.height,
                                                        g.stream.wavelet,
                                                        PatchWaveletLevels(g.stream, g.headers[i])));
  }
  if (!mask_decoder.InsideInterval()) return CorruptData("geometry section: corrupt masks");
  return g;
}

StatusOr<PointList> DecodePositionSection(GeometrySection *geometry, const uint8_t *data,
                                          size_t size, size_t *consumed,
                                          PositionDecodeInfo *info) {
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
  HF_ASSIGN_OR_RETURN(InterleavedTarpDecoding decoded,
                      DecodeInterleavedTarp(layouts, plans, geometry->stream.height_min_exponent,
                                            data + header_bytes, present, declared, budget));
  for (size_t i = 0; i < n; ++i) {
    Patch &p = geometry->patches.patches[i];
    if (decoded.passes[i] > 0) {
      HF_RETURN_IF_ERROR(InverseWavelet(geometry->layouts[i], &decoded.coefficients[i]));
      p.heights = std::move(decoded.coefficients[i]);
    } else {
      p.heights.assign(p.mask.size(), 0.0);
    }
  }
  if (info != nullptr) {
    info->truncated = present < declared;
    info->units_planned = decoded.units_planned;
    info->units_decoded = decoded.units_decoded;
    info->passes = std::move(decoded.passes);
  }
  *consumed = header_bytes + std::min(present, declared);
  return ReconstructPoints(geometry->patches);
}

}  // namespace hf
