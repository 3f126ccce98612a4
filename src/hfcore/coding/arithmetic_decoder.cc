#include "hfcore/coding/arithmetic_decoder.h"

#include <algorithm>

namespace hf {
namespace {

constexpr uint64_t kWordMask = 0xFFFFFFFFu;
constexpr uint64_t kBottom = uint64_t{1} << 16;

}  // namespace

ArithmeticDecoder::ArithmeticDecoder(const uint8_t *data, size_t size)
    : data_(data), size_(data == nullptr ? 0 : size) {
  for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | NextByte();
}

uint32_t ArithmeticDecoder::DecodeRawBits(int count) {
  uint32_t value = 0;
  for (int i = 0; i < std::min(count, 32); ++i) {
    value = (value << 1) | (DecodeBit(kProbabilityHalf) ? 1u : 0u);
  }
  return value;
}

bool ArithmeticDecoder::InsideInterval() const { return ((code_ - low_) & kWordMask) < range_; }

void ArithmeticDecoder::Normalize() {
  // Mirrors ArithmeticEncoder::Normalize(); each emitted byte there is a byte read here.
  for (;;) {
    if (((low_ ^ (low_ + range_ - 1)) >> 24) == 0) {
      low_ = (low_ << 8) & kWordMask;
      code_ = ((code_ << 8) | NextByte()) & kWordMask;
      range_ <<= 8;
    } else if (range_ < kBottom) {
      range_ = kBottom - (low_ & (kBottom - 1));
    } else {
      return;
    }
  }
}

}  // namespace hf
