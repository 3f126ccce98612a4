// Fuzz target "mask": the context-coded support masks and the wavelet layouts built on them.
// Input: u8 count (1 + count % 4 masks); per mask u16 width - 1, u16 height - 1 (each taken
// modulo 1024; at most 2^16 cells in all); then the arithmetic-coded stream.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fuzz/harness.h"
#include "fuzz/harness_util.h"
#include "hfcore/coding/arithmetic_decoder.h"
#include "hfcore/coding/arithmetic_encoder.h"
#include "hfcore/coding/mask_decoder.h"
#include "hfcore/coding/mask_encoder.h"
#include "hfcore/coding/wavelet.h"

namespace hfdraco {
namespace fuzz {
namespace {

// SA-DWT and zero-padding layouts of `mask`, their invariants, and perfect reconstruction.
std::string CheckLayouts(const std::vector<uint8_t> &mask, int width, int height) {
  const size_t masked = static_cast<size_t>(std::count(mask.begin(), mask.end(), 1));
  for (const hf::WaveletMode mode : {hf::WaveletMode::kShapeAdaptive, hf::WaveletMode::kZeroPadding}) {
    auto layout_or = hf::MakeWaveletLayout(mask, width, height, mode, 4);
    if (!layout_or.ok()) return "no wavelet layout for a valid mask: " + layout_or.status().message();
    const hf::WaveletLayout &layout = layout_or.value();
    if (mode == hf::WaveletMode::kShapeAdaptive && layout.num_coefficients != masked)
      return "SA-DWT coefficient count differs from the masked cell count";
    if (mode == hf::WaveletMode::kZeroPadding && layout.num_coefficients < masked)
      return "zero padding codes fewer coefficients than masked cells";
    for (size_t i = 0; i < layout.subband_index.size(); ++i)
      if (layout.subband_index[i] >= layout.subbands.size()) return "subband index out of range";
    if (mask.size() > (1u << 14)) continue;  // the round trip below is the slow part
    std::vector<double> heights(mask.size());
    for (size_t i = 0; i < heights.size(); ++i)
      heights[i] = mask[i] ? std::sin(0.37 * static_cast<double>(i)) + 0.01 * (i % 7) : 0.0;
    std::vector<double> values = heights;
    if (!hf::ForwardWavelet(layout, &values).ok() || !hf::InverseWavelet(layout, &values).ok())
      return "wavelet transform failed on its own layout";
    for (size_t i = 0; i < heights.size(); ++i) {
      if (!(std::abs(values[i] - heights[i]) <= 1e-9))
        return "wavelet transform does not reconstruct cell " + std::to_string(i);
    }
  }
  return "";
}

}  // namespace

std::string RunMask(const uint8_t *data, size_t size) {
  InputReader in(data, size);
  const int count = 1 + in.U8() % 4;
  std::vector<int> widths(count), heights(count);
  size_t cells = 0;
  for (int k = 0; k < count; ++k) {
    widths[k] = 1 + in.U16() % 1024;
    heights[k] = 1 + in.U16() % 1024;
    cells += static_cast<size_t>(widths[k]) * heights[k];
  }
  if (cells > (size_t{1} << 16)) return "";  // keeps every execution fast

  hf::ArithmeticDecoder decoder(in.rest(), in.rest_size());
  hf::MaskModels models;
  std::vector<std::vector<uint8_t>> masks(count);
  for (int k = 0; k < count; ++k) {
    auto mask = hf::DecodeMask(widths[k], heights[k], &decoder, &models);
    if (!mask.ok()) return "DecodeMask failed on a valid grid: " + mask.status().message();
    masks[k] = std::move(mask).value();
    if (masks[k].size() != static_cast<size_t>(widths[k]) * heights[k]) return "mask size";
    for (uint8_t m : masks[k])
      if (m > 1) return "mask entry other than 0 or 1";
  }
  // Whatever decodes re-encodes to a stream that decodes to the same masks.
  hf::ArithmeticEncoder encoder;
  hf::MaskModels encoder_models;
  for (int k = 0; k < count; ++k) {
    if (!hf::EncodeMask(masks[k], widths[k], heights[k], &encoder, &encoder_models).ok())
      return "EncodeMask failed on a decoded mask";
  }
  const std::vector<uint8_t> stream = encoder.Finish();
  hf::ArithmeticDecoder again(stream.data(), stream.size());
  hf::MaskModels again_models;
  for (int k = 0; k < count; ++k) {
    auto mask = hf::DecodeMask(widths[k], heights[k], &again, &again_models);
    if (!mask.ok() || mask.value() != masks[k]) return "mask round trip differs";
  }
  if (!again.InsideInterval()) return "re-encoded mask stream ends outside its interval";
  for (int k = 0; k < count; ++k) {
    const std::string problem = CheckLayouts(masks[k], widths[k], heights[k]);
    if (!problem.empty()) return problem;
  }
  return "";
}

}  // namespace fuzz
}  // namespace hfdraco
