#include "hfcore/coding/mask_decoder.h"

#include "hfcore/coding/grid.h"
#include "hfcore/coding/mask_context.h"

namespace hf {

StatusOr<std::vector<uint8_t>> DecodeMask(int width, int height, ArithmeticDecoder *decoder,
                                          MaskModels *shared_models) {
  HF_RETURN_IF_ERROR(ValidateGrid(width, height, SIZE_MAX, "DecodeMask"));
  if (decoder == nullptr) return InvalidArgument("DecodeMask: no decoder");
  std::vector<uint8_t> mask(static_cast<size_t>(width) * height, 0);
  if (mask.empty()) return mask;
  MaskModels local_models;
  std::vector<AdaptiveBitModel> &models = (shared_models ? shared_models : &local_models)->models;
  // mask_internal::MaskContext, kept as three sliding windows: bits x-1..x+1 of row y-2,
  // x-2..x+2 of row y-1 and x-2..x-1 of row y (the template's order, MSB first).
  static_assert(mask_internal::kTemplateSize == 10, "the windows below spell out the template");
  for (int y = 0; y < height; ++y) {
    uint8_t *row = mask.data() + static_cast<size_t>(y) * width;
    const uint8_t *up1 = y >= 1 ? row - width : nullptr;
    const uint8_t *up2 = y >= 2 ? row - 2 * static_cast<size_t>(width) : nullptr;
    auto at = [width](const uint8_t *line, int x) -> uint32_t {
      return line != nullptr && x >= 0 && x < width && line[x] != 0 ? 1u : 0u;
    };
    uint32_t w2 = (at(up2, -1) << 2) | (at(up2, 0) << 1) | at(up2, 1);
    uint32_t w1 = (at(up1, -2) << 4) | (at(up1, -1) << 3) | (at(up1, 0) << 2) | (at(up1, 1) << 1) |
                  at(up1, 2);
    uint32_t w0 = 0;
    for (int x = 0; x < width; ++x) {
      const uint32_t context = (w2 << 7) | (w1 << 2) | w0;
      const bool bit = decoder->DecodeAdaptiveBit(&models[context]);
      row[x] = bit;
      w2 = ((w2 << 1) | at(up2, x + 2)) & 7u;
      w1 = ((w1 << 1) | at(up1, x + 3)) & 31u;
      w0 = ((w0 << 1) | (bit ? 1u : 0u)) & 3u;
    }
  }
  return mask;
}

}  // namespace hf
