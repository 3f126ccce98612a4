// Fuzz target "tarp": the interleaved tarp decoder (tarp_interleave.h) and the inverse
// wavelet of up to four patches, as the position section uses them.
// Input: u8 flags (bits 0-1: patches - 1; bit 2: zero padding; bits 3-6: levels % 9);
// s8 e_min (clamped to -100..100); u8 cut (0: complete stream; else the stream is declared
// `cut` bytes longer than the data holds); per patch: u8 width - 1, u8 height - 1, u8 planes
// (% 64: e_max = e_min + planes; 52 or more must be refused by the position header), u8 passes (% (2 planes + 2)), then the mask, one bit per
// cell, MSB first (cells past the end of the input are in the mask); then the stream.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fuzz/harness.h"
#include "fuzz/harness_util.h"
#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/syntax.h"
#include "hfcore/coding/tarp_interleave.h"
#include "hfcore/coding/wavelet.h"

namespace hfdraco {
namespace fuzz {

std::string RunTarp(const uint8_t *data, size_t size) {
  InputReader in(data, size);
  const uint8_t flags = in.U8();
  const int patches = 1 + (flags & 3);
  const hf::WaveletMode mode =
      (flags & 4) ? hf::WaveletMode::kZeroPadding : hf::WaveletMode::kShapeAdaptive;
  const int levels = ((flags >> 3) & 15) % 9;
  const int min_exponent = std::max(-100, std::min(100, static_cast<int>(static_cast<int8_t>(in.U8()))));
  const size_t cut = in.U8();

  std::vector<hf::WaveletLayout> layouts(patches);
  std::vector<hf::TarpPlan> plans(patches);
  for (int k = 0; k < patches; ++k) {
    const int width = 1 + in.U8(), height = 1 + in.U8();
    const int planes = in.U8() % 64;
    plans[k].max_exponent = min_exponent + planes;
    plans[k].passes = in.U8() % (2 * planes + 2);
    if (planes >= hf::kMaxBitplanes && plans[k].passes > 0) {
      if (plans[k].max_exponent > 127) return "";  // no header can say so
      // Beyond binary64's precision: the position header must refuse such a patch.
      hf::StreamHeader stream;
      stream.height_min_exponent = static_cast<int8_t>(min_exponent);
      hf::WaveletStreamHeader header;
      header.passes = static_cast<uint32_t>(plans[k].passes);
      header.max_exponent = static_cast<int8_t>(plans[k].max_exponent);
      hf::BitWriter writer;
      hf::WriteWaveletStreamHeader(stream, header, &writer);
      hf::BitReader reader(writer.bytes().data(), writer.bytes().size());
      if (hf::ParseWaveletStreamHeader(stream, &reader, &header).ok())
        return "a position header with " + std::to_string(planes + 1) + " bit planes parses";
      return "";
    }
    std::vector<uint8_t> mask(static_cast<size_t>(width) * height, 1);
    size_t taken = 0;
    const uint8_t *bits = in.Take((mask.size() + 7) / 8, &taken);
    for (size_t i = 0; i < mask.size() && i / 8 < taken; ++i) mask[i] = (bits[i / 8] >> (7 - i % 8)) & 1;
    auto layout = hf::MakeWaveletLayout(mask, width, height, mode, levels);
    if (!layout.ok()) return "no wavelet layout for a valid mask: " + layout.status().message();
    layouts[k] = std::move(layout).value();
  }
  std::vector<const hf::WaveletLayout *> layout_ptrs(patches);
  for (int k = 0; k < patches; ++k) layout_ptrs[k] = &layouts[k];

  if (hf::TarpCellPasses(layout_ptrs, plans) > (uint64_t{1} << 20)) return "";  // stay fast

  const size_t present = in.rest_size();
  const size_t declared = present + cut;
  auto decoded_or = hf::DecodeInterleavedTarp(layout_ptrs, plans, min_exponent, in.rest(), present,
                                              declared, UINT64_MAX);
  if (!decoded_or.ok()) return "a valid plan failed to decode: " + decoded_or.status().message();
  hf::InterleavedTarpDecoding decoded = std::move(decoded_or).value();
  if (cut == 0 && decoded.units_decoded != decoded.units_planned) return "complete stream cut short";
  for (int k = 0; k < patches; ++k) {
    const std::vector<double> &c = decoded.coefficients[k];
    if (c.size() != layouts[k].coefficient_mask.size()) return "coefficient array size";
    if (decoded.passes[k] > plans[k].passes) return "more passes decoded than planned";
    const double bound = std::ldexp(1.0, plans[k].max_exponent + 1);
    for (size_t i = 0; i < c.size(); ++i) {
      if (!layouts[k].coefficient_mask[i] && c[i] != 0.0) return "value outside the coded positions";
      if (!(std::abs(c[i]) < bound)) return "coefficient beyond 2^(e_max + 1)";
    }
  }
  if (cut > 0) {
    // Accepted passes depend only on bytes present: any continuation decodes them alike.
    std::vector<hf::TarpPlan> accepted = plans;
    for (int k = 0; k < patches; ++k) accepted[k].passes = decoded.passes[k];
    std::vector<uint8_t> continued(in.rest(), in.rest() + present);
    continued.resize(declared, 0xA5);
    auto complete = hf::DecodeInterleavedTarp(layout_ptrs, accepted, min_exponent,
                                              continued.data(), declared, declared, UINT64_MAX);
    if (!complete.ok()) return "accepted passes do not decode";
    for (int k = 0; k < patches; ++k) {
      if (complete.value().coefficients[k] != decoded.coefficients[k])
        return "truncated decode differs from the complete decode of its passes, patch " +
               std::to_string(k);
    }
  }
  for (int k = 0; k < patches; ++k) {
    if (!hf::InverseWavelet(layouts[k], &decoded.coefficients[k]).ok()) return "inverse wavelet failed";
    for (size_t i = 0; i < decoded.coefficients[k].size(); ++i) {
      if (!std::isfinite(decoded.coefficients[k][i])) return "non-finite height";
      if (!layouts[k].pixel_mask[i] && decoded.coefficients[k][i] != 0.0) return "height outside the mask";
    }
  }
  return "";
}

}  // namespace fuzz
}  // namespace hfdraco
