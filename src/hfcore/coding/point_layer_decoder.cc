#include "hfcore/coding/point_layer_decoder.h"

#include <array>
#include <cmath>

#include "hfcore/coding/arithmetic_decoder.h"
#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/point_layer_model.h"

namespace hf {
namespace {

uint64_t DecodeUniform(uint64_t size, ArithmeticDecoder *coder) {
  uint64_t value = 0;
  while (size > 1) {
    const uint64_t lower = (size + 1) / 2;
    if (coder->DecodeBit(UpperPartProbability(size, lower))) {
      value += lower;
      size -= lower;
    } else {
      size = lower;
    }
  }
  return value;
}

struct LayerDecoder {
  ArithmeticDecoder *coder;
  PointLayerModels models;
  std::array<double, 3> corner;  // box_min + origin * step
  double step;
  PointList *out;

  // `prefix` holds the coordinate bits fixed so far, shifted up by the bits still to come.
  // Each node holds n <= its capacity points (the split ranges keep it so), so a node with
  // no bits left has one point.
  void Node(uint64_t n, std::array<int, 3> bits, std::array<uint64_t, 3> prefix) {
    if (n == 1) {
      Vec3 p;
      for (int a = 0; a < 3; ++a) {
        const uint64_t q = prefix[a] | (bits[a] > 0 ? coder->DecodeRawBits(bits[a]) : 0);
        p[a] = corner[a] + (static_cast<double>(q) + 0.5) * step;
      }
      out->push_back(p);
      return;
    }
    const int axis = LayerSplitAxis(bits);
    --bits[axis];
    const uint64_t capacity = LayerCapacity(bits[0] + bits[1] + bits[2]);
    const uint64_t lo = n > capacity ? n - capacity : 0, hi = std::min(n, capacity);
    uint64_t lower_count;
    if (lo == 0 && hi == n) {
      const int bucket = PointLayerModels::Bucket(n);
      if (coder->DecodeAdaptiveBit(&models.one_sided[bucket])) {
        lower_count = coder->DecodeAdaptiveBit(&models.all_in_upper[bucket]) ? 0 : n;
      } else {
        lower_count = 1 + DecodeUniform(n - 1, coder);
      }
    } else {
      lower_count = lo + DecodeUniform(hi - lo + 1, coder);
    }
    if (lower_count > 0) Node(lower_count, bits, prefix);
    if (lower_count < n) {
      prefix[axis] |= uint64_t{1} << bits[axis];
      Node(n - lower_count, bits, prefix);
    }
  }
};

}  // namespace

StatusOr<PointList> DecodePointLayer(const StreamHeader &stream, const uint8_t *data,
                                     size_t size, size_t *consumed) {
  *consumed = 0;
  PointList points;
  if (stream.version < kFirstVersionWithPointLayer) return points;
  BitReader reader(data, size);
  PointLayerHeader header;
  HF_RETURN_IF_ERROR(ParsePointLayerHeader(&reader, &header));
  const size_t header_bytes = reader.bytes_consumed();
  if (header.count == 0) {
    *consumed = header_bytes;
    return points;
  }
  if (header.stream_bytes > size - header_bytes)
    return CorruptData("point layer: truncated stream");
  ArithmeticDecoder coder(data + header_bytes, header.stream_bytes);
  LayerDecoder decoder{&coder, PointLayerModels(), {}, std::ldexp(1.0, header.step_exponent),
                       &points};
  for (int a = 0; a < 3; ++a)
    decoder.corner[a] = static_cast<double>(stream.box_min[a]) +
                        static_cast<double>(header.origin[a]) * decoder.step;
  points.reserve(header.count);
  decoder.Node(header.count, {header.bits[0], header.bits[1], header.bits[2]}, {0, 0, 0});
  if (!coder.InsideInterval()) return CorruptData("point layer: corrupt stream");
  *consumed = header_bytes + header.stream_bytes;
  return points;
}

}  // namespace hf
