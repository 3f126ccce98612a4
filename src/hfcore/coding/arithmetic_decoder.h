// Decoder for ArithmeticEncoder streams (see arithmetic_encoder.h for the design). Reads zeros
// past the end of the data and never reads out of bounds; on garbage input it simply decodes
// garbage symbols, so callers must bound how many symbols they decode.
#ifndef HFCORE_CODING_ARITHMETIC_DECODER_H_
#define HFCORE_CODING_ARITHMETIC_DECODER_H_

#include <cstddef>
#include <cstdint>

#include "hfcore/coding/bit_model.h"

namespace hf {

class ArithmeticDecoder {
 public:
  // `data` must stay valid while decoding; size 0 is allowed (all zeros).
  ArithmeticDecoder(const uint8_t *data, size_t size);

  // Inline: the tarp and mask decoders call it once per symbol.
  bool DecodeBit(uint32_t probability_of_one) {
    const uint64_t range_one = (range_ * ClampProbability(probability_of_one)) >> kProbabilityBits;
    const uint64_t range_zero = range_ - range_one;
    // Offset of the code value in the interval; wraps to a huge value if the code is below
    // low, which can only happen for truncated or corrupt streams.
    const uint64_t offset = (code_ - low_) & 0xFFFFFFFFu;
    const bool bit = offset >= range_zero;
    if (bit) {
      low_ += range_zero;
      range_ = range_one;
    } else {
      range_ = range_zero;
    }
    // Normalize()'s first test, inline: most symbols need no renormalisation.
    if (range_ >= (uint64_t{1} << 16) && ((low_ ^ (low_ + range_ - 1)) >> 24) != 0) return bit;
    Normalize();
    return bit;
  }
  bool DecodeBitWithProbability(double probability_of_one) {
    return DecodeBit(QuantizeProbability(probability_of_one));
  }
  bool DecodeAdaptiveBit(AdaptiveBitModel *model) {
    const bool bit = DecodeBit(model->probability_of_one());
    model->Update(bit);
    return bit;
  }
  uint32_t DecodeRawBits(int count);

  // True while the code value lies inside the current interval. Always true when the stream
  // was truncated at a mark's length or longer and no more symbols than the encoder coded
  // before that mark have been decoded; false proves the stream was cut too short, corrupted
  // or over-read.
  bool InsideInterval() const;

  // Bytes read so far, counting the 4-byte window and the zeros read past the end: every
  // symbol decoded so far depends on the first bytes_consumed() bytes only.
  size_t bytes_consumed() const { return consumed_; }

 private:
  void Normalize();
  uint8_t NextByte() {
    ++consumed_;
    return position_ < size_ ? data_[position_++] : 0;
  }

  const uint8_t *data_;
  size_t size_;
  size_t position_ = 0;
  size_t consumed_ = 0;
  uint64_t low_ = 0;
  uint64_t range_ = uint64_t{1} << 32;
  uint64_t code_ = 0;  // the next 32 bits of the stream at the position of low_
};

}  // namespace hf

#endif  // HFCORE_CODING_ARITHMETIC_DECODER_H_
