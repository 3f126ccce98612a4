#include "hfcore/colour_decoder.h"

#include <algorithm>
#include <utility>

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
                           ColourDecodeInfo *info, int threads,
                           std::function<void()> beside) {
  // `beside` runs exactly once: as a task among the streams, else when this returns.
  struct RunOnReturn {
    std::function<void()> *work;
    ~RunOnReturn() {
      if (*work) std::exchange(*work, nullptr)();
    }
  } run_beside{&beside};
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
  // The streams, one after the other; a cut section leaves the later ones short or empty.
  const size_t present = size - offset;
  const size_t streams = header.stream_bytes.size();
  std::vector<size_t> stream_offset(streams + 1, 0);
  for (size_t s = 0; s < streams; ++s)
    stream_offset[s + 1] = stream_offset[s] + header.stream_bytes[s];
  const size_t declared = stream_offset[streams];
  std::vector<std::vector<size_t>> stream_planes(streams);
  std::vector<std::vector<const WaveletLayout *>> layouts(streams);
  std::vector<std::vector<TarpPlan>> plans(streams);
  std::vector<size_t> stream_present(streams), budget(streams);
  for (size_t s = 0; s < streams; ++s) {
    stream_planes[s] = ColourStreamPlanes(header.version, s, n);
    for (const size_t k : stream_planes[s]) {
      layouts[s].push_back(&geometry.layouts[k / 3]);
      plans[s].push_back(
          {header.planes[k].max_exponent, static_cast<int>(header.planes[k].passes)});
    }
    stream_present[s] = present > stream_offset[s] ? std::min<size_t>(present - stream_offset[s],
                                                                       header.stream_bytes[s])
                                                   : 0;
    // Every pass scans its whole grid: the work is tied to each stream's bytes (syntax.h), as
    // for the heights.
    budget[s] = kMaxCellPassesPerByte * (geometry.mask_bytes + stream_present[s]);
    const uint64_t cell_passes = TarpCellPasses(layouts[s], plans[s]);
    if (stream_present[s] == header.stream_bytes[s] && cell_passes > budget[s])
      return CorruptData("colour section: " + std::to_string(cell_passes) + " cell passes for " +
                         std::to_string(geometry.mask_bytes + header.stream_bytes[s]) +
                         " bytes (at most " + std::to_string(kMaxCellPassesPerByte) + " per byte)");
  }
  // The streams are independent: each is decoded and its planes transformed back on one
  // thread, side by side (a short chroma stream's transforms overlap the luma stream's
  // decoding).
  std::vector<StatusOr<InterleavedTarpDecoding>> decoded_streams(
      streams, StatusOr<InterleavedTarpDecoding>(InterleavedTarpDecoding()));
  // Tasks in the order they are handed out: the first (luma, the longest) stream, `beside`,
  // then the others.
  const bool has_beside = static_cast<bool>(beside);
  ParallelForRange(streams + (has_beside ? 1 : 0), threads, 1, [&](size_t begin, size_t end) {
    for (size_t task = begin; task < end; ++task) {
      if (has_beside && task == 1) {
        std::exchange(beside, nullptr)();
        continue;
      }
      const size_t s = has_beside && task > 1 ? task - 1 : task;
      decoded_streams[s] = DecodeInterleavedTarp(
          layouts[s], plans[s], header.min_exponent, data + offset + stream_offset[s],
          stream_present[s], header.stream_bytes[s], budget[s], 1);
      if (!decoded_streams[s].ok()) continue;
      InterleavedTarpDecoding &d = decoded_streams[s].value();
      for (size_t j = 0; j < stream_planes[s].size(); ++j) {
        if (d.passes[j] == 0) continue;  // zeros: mid-grey
        const Status inverse = InverseWavelet(*layouts[s][j], &d.coefficients[j]);
        if (!inverse.ok()) {
          decoded_streams[s] = inverse;
          break;
        }
      }
    }
  });
  std::vector<std::vector<double>> values(3 * n);
  for (size_t s = 0; s < streams; ++s) {
    if (!decoded_streams[s].ok()) return decoded_streams[s].status();
    InterleavedTarpDecoding &d = decoded_streams[s].value();
    inf.units_planned += d.units_planned;
    inf.units_decoded += d.units_decoded;
    for (size_t j = 0; j < stream_planes[s].size(); ++j)
      values[stream_planes[s][j]] = std::move(d.coefficients[j]);
  }
  inf.truncated = inf.truncated || present < declared;
  std::vector<size_t> first(n + 1, 0);
  for (size_t i = 0; i < n; ++i) first[i + 1] = first[i] + geometry.patches.patches[i].MaskedCount();
  ParallelForRange(n, threads, 4, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const Patch &patch = geometry.patches.patches[i];
      const double *planes[3] = {values[3 * i].data(), values[3 * i + 1].data(),
                                 values[3 * i + 2].data()};
      size_t point = first[i];
      for (size_t cell = 0; cell < patch.mask.size(); ++cell) {
        if (!patch.mask[cell]) continue;
        const Vec3 ycbcr(128.0 + planes[0][cell], 128.0 + planes[1][cell], 128.0 + planes[2][cell]);
        Bt709ToRgb8(ycbcr, rgb + 3 * point++);
      }
    }
  });
  for (size_t j = 0; j < layer.size(); ++j) Bt709ToRgb8(layer[j], rgb + 3 * (first[n] + j));
  *consumed = offset + std::min(present, declared);
  return Status::Ok();
}

}  // namespace hf
