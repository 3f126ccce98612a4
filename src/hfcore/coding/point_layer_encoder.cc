#include "hfcore/coding/point_layer_encoder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "hfcore/coding/arithmetic_encoder.h"
#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/point_layer_model.h"

namespace hf {
namespace {

using Cell = std::array<uint32_t, 3>;  // coordinates in cells from the layer's corner

void EncodeUniform(uint64_t value, uint64_t size, ArithmeticEncoder *coder) {
  while (size > 1) {
    const uint64_t lower = (size + 1) / 2;
    const bool upper = value >= lower;
    coder->EncodeBit(upper, UpperPartProbability(size, lower));
    if (upper) {
      value -= lower;
      size -= lower;
    } else {
      size = lower;
    }
  }
}

void EncodeNode(std::vector<Cell>::iterator begin, std::vector<Cell>::iterator end,
                std::array<int, 3> bits, ArithmeticEncoder *coder, PointLayerModels *models) {
  const uint64_t n = static_cast<uint64_t>(end - begin);
  if (n == 1) {
    for (int a = 0; a < 3; ++a)
      if (bits[a] > 0) coder->EncodeRawBits((*begin)[a] & ((uint32_t{1} << bits[a]) - 1), bits[a]);
    return;
  }
  // n >= 2 distinct cells: a coordinate bit is left.
  const int axis = LayerSplitAxis(bits);
  const uint32_t bit = uint32_t{1} << (bits[axis] - 1);
  const auto middle = std::partition(begin, end, [&](const Cell &c) { return !(c[axis] & bit); });
  const uint64_t lower_count = static_cast<uint64_t>(middle - begin);
  --bits[axis];
  const uint64_t capacity = LayerCapacity(bits[0] + bits[1] + bits[2]);
  const uint64_t lo = n > capacity ? n - capacity : 0, hi = std::min(n, capacity);
  if (lo == 0 && hi == n) {
    const int bucket = PointLayerModels::Bucket(n);
    const bool one_sided = lower_count == 0 || lower_count == n;
    coder->EncodeAdaptiveBit(one_sided, &models->one_sided[bucket]);
    if (one_sided) {
      coder->EncodeAdaptiveBit(lower_count == 0, &models->all_in_upper[bucket]);
    } else {
      EncodeUniform(lower_count - 1, n - 1, coder);
    }
  } else {
    EncodeUniform(lower_count - lo, hi - lo + 1, coder);
  }
  if (lower_count > 0) EncodeNode(begin, middle, bits, coder, models);
  if (lower_count < n) EncodeNode(middle, end, bits, coder, models);
}

}  // namespace

StatusOr<std::vector<uint8_t>> EncodePointLayer(const StreamHeader &stream,
                                                const PointList &points, int step_exponent) {
  PointLayerHeader header;
  BitWriter writer;
  if (points.empty()) {
    WritePointLayerHeader(header, &writer);
    return writer.bytes();
  }
  if (step_exponent < -128 || step_exponent > 127)
    return InvalidArgument("point layer: step exponent out of range");
  header.step_exponent = static_cast<int8_t>(step_exponent);
  const double step = std::ldexp(1.0, step_exponent);
  // Cells from the stream's box corner, in double (exact for |cell| < 2^53).
  std::vector<std::array<double, 3>> cells(points.size());
  std::array<double, 3> lowest, highest;
  lowest.fill(INFINITY);
  highest.fill(-INFINITY);
  for (size_t i = 0; i < points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const double c = std::floor((points[i][a] - static_cast<double>(stream.box_min[a])) / step);
      if (!std::isfinite(c)) return InvalidArgument("point layer: non-finite point");
      cells[i][a] = c;
      lowest[a] = std::min(lowest[a], c);
      highest[a] = std::max(highest[a], c);
    }
  }
  std::vector<Cell> local(points.size());
  for (int a = 0; a < 3; ++a) {
    if (lowest[a] < INT32_MIN || lowest[a] > INT32_MAX)
      return InvalidArgument("point layer: the step is too fine for the points' position");
    const double extent = highest[a] - lowest[a];
    if (extent >= std::ldexp(1.0, kMaxLayerAxisBits))
      return InvalidArgument("point layer: the points span more than 2^" +
                             std::to_string(kMaxLayerAxisBits) + " cells (the step is too fine)");
    header.origin[a] = static_cast<int32_t>(lowest[a]);
    int b = 0;
    while (std::ldexp(1.0, b) <= extent) ++b;
    header.bits[a] = static_cast<uint8_t>(b);
    for (size_t i = 0; i < points.size(); ++i)
      local[i][a] = static_cast<uint32_t>(cells[i][a] - lowest[a]);
  }
  // Points in one cell decode to one point.
  std::sort(local.begin(), local.end());
  local.erase(std::unique(local.begin(), local.end()), local.end());
  header.count = static_cast<uint32_t>(local.size());

  ArithmeticEncoder coder;
  PointLayerModels models;
  EncodeNode(local.begin(), local.end(), {header.bits[0], header.bits[1], header.bits[2]},
             &coder, &models);
  std::vector<uint8_t> stream_bytes = coder.Finish();
  // Zero bytes decode as the zeros past the end: padding keeps the count within the cap.
  const uint64_t min_bytes = (header.count + kMaxLayerPointsPerByte - 1) / kMaxLayerPointsPerByte;
  if (stream_bytes.size() < min_bytes) stream_bytes.resize(min_bytes, 0);
  header.stream_bytes = static_cast<uint32_t>(stream_bytes.size());
  WritePointLayerHeader(header, &writer);
  std::vector<uint8_t> out = writer.bytes();
  out.insert(out.end(), stream_bytes.begin(), stream_bytes.end());
  return out;
}

}  // namespace hf
