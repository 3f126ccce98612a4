#include "hfcore/colour_decoder.h"

#include <algorithm>

#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/layer_colours.h"
#include "hfcore/coding/syntax.h"
#include "hfcore/coding/tarp_interleave.h"
#include "hfcore/coding/wavelet.h"
#include "hfcore/colour_space.h"
#include "hfcore/parallel.h"

namespace hf {

Status DecodeColourSection(const GeometrySection &geometry, size_t layer_points,
                           const uint8_t *data, size_t size, size_t *consumed, uint8_t *rgb,
                           ColourDecodeInfo *info, int threads) {
  ColourDecodeInfo local;
  ColourDecodeInfo &inf = info ? *info : local;
  inf = ColourDecodeInfo();
  const size_t n = geometry.patches.patches.size();
  const size_t total = geometry.num_points + layer_points;
  *consumed = 0;
  if (size == 0) {
    inf.absent = true;
    std::fill(rgb, rgb + 3 * total, uint8_t{128});
    return Status::Ok();
  }
  BitReader reader(data, size);
  ColourHeader header;
  HF_RETURN_IF_ERROR(
      ParseColourHeader(static_cast<uint32_t>(n), layer_points > 0, &reader, &header));
  size_t offset = reader.bytes_consumed();
  // The layer's colours, whole or not at all (a cut layer stream leaves its points grey).
  PointList layer;
  if (layer_points > 0) {
    if (size - offset >= header.layer_bytes) {
      // Each point costs at least three decisions; a stream of a few bytes cannot name more
      // points than the geometry has, which bounds the work already.
      layer = DecodeLayerColours(data + offset, header.layer_bytes, layer_points,
                                 header.layer_step_exponent);
      offset += header.layer_bytes;
    } else {
      inf.truncated = true;
      layer.assign(layer_points, Vec3(128, 128, 128));
      offset = size;
    }
  }
  const size_t present = size - offset;
  const size_t declared = header.stream_bytes;
  std::vector<const WaveletLayout *> layouts(3 * n);
  std::vector<TarpPlan> plans(3 * n);
  for (size_t k = 0; k < 3 * n; ++k) {
    layouts[k] = &geometry.layouts[k / 3];
    plans[k].passes = static_cast<int>(header.planes[k].passes);
    plans[k].max_exponent = header.planes[k].max_exponent;
  }
  // Every pass scans its whole grid: the work is tied to the bytes (syntax.h), as for the
  // heights.
  const uint64_t cell_passes = TarpCellPasses(layouts, plans);
  const uint64_t budget = kMaxCellPassesPerByte * (geometry.mask_bytes + std::min(present, declared));
  if (present >= declared && cell_passes > budget)
    return CorruptData("colour section: " + std::to_string(cell_passes) + " cell passes for " +
                       std::to_string(geometry.mask_bytes + declared) + " bytes (at most " +
                       std::to_string(kMaxCellPassesPerByte) + " per byte)");
  HF_ASSIGN_OR_RETURN(InterleavedTarpDecoding decoded,
                      DecodeInterleavedTarp(layouts, plans, header.min_exponent, data + offset,
                                            present, declared, budget, threads));
  inf.truncated = inf.truncated || present < declared;
  inf.units_planned = decoded.units_planned;
  inf.units_decoded = decoded.units_decoded;
  std::vector<size_t> first(n + 1, 0);
  for (size_t i = 0; i < n; ++i) first[i + 1] = first[i] + geometry.patches.patches[i].MaskedCount();
  std::vector<Status> status(n);
  ParallelForRange(n, threads, 1, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      for (int c = 0; c < 3 && status[i].ok(); ++c)
        if (decoded.passes[3 * i + c] > 0)
          status[i] = InverseWavelet(geometry.layouts[i], &decoded.coefficients[3 * i + c]);
      if (!status[i].ok()) continue;
      const Patch &patch = geometry.patches.patches[i];
      size_t point = first[i];
      for (size_t cell = 0; cell < patch.mask.size(); ++cell) {
        if (!patch.mask[cell]) continue;
        Vec3 ycbcr;
        for (int c = 0; c < 3; ++c) ycbcr[c] = 128.0 + decoded.coefficients[3 * i + c][cell];
        Bt709ToRgb8(ycbcr, rgb + 3 * point++);
      }
    }
  });
  for (const Status &s : status) HF_RETURN_IF_ERROR(s);
  for (size_t j = 0; j < layer.size(); ++j) Bt709ToRgb8(layer[j], rgb + 3 * (first[n] + j));
  *consumed = offset + std::min(present, declared);
  return Status::Ok();
}

}  // namespace hf
