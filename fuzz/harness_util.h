// Input layouts of the fuzz targets: a few fixed bytes at the front, the payload after them.
#ifndef FUZZ_HARNESS_UTIL_H_
#define FUZZ_HARNESS_UTIL_H_

#include <cstddef>
#include <cstdint>

namespace hfdraco {
namespace fuzz {

// Reads the front of a fuzz input; past the end it returns zeros (so short inputs still run).
class InputReader {
 public:
  InputReader(const uint8_t *data, size_t size) : data_(data), size_(size) {}
  uint8_t U8() { return position_ < size_ ? data_[position_++] : 0; }
  uint16_t U16() {
    const uint16_t lo = U8();
    return static_cast<uint16_t>(lo | (U8() << 8));
  }
  // The next `count` bytes (fewer at the end); advances past them.
  const uint8_t *Take(size_t count, size_t *taken) {
    const size_t left = size_ - (position_ < size_ ? position_ : size_);
    *taken = count < left ? count : left;
    const uint8_t *p = data_ + (position_ < size_ ? position_ : size_);
    position_ += *taken;
    return p;
  }
  const uint8_t *rest() const { return data_ + (position_ < size_ ? position_ : size_); }
  size_t rest_size() const { return position_ < size_ ? size_ - position_ : 0; }

 private:
  const uint8_t *data_;
  size_t size_;
  size_t position_ = 0;
};

// Draco 1.5.5 sizes a point cloud's attribute arrays from the int32 point count after the
// header before it reads any value (PointAttribute::Reset), and its metadata decoder sizes
// strings and arrays from varints; a few bytes can make it allocate gigabytes, which the
// sanitizer reports as out of memory. That is Draco's (fuzz/README.md); inputs that make a
// stock decoder do it are skipped so that the fuzzers look for problems of ours.
inline bool StockDracoWouldOverAllocate(const uint8_t *data, size_t size) {
  if (size < 11 || data[0] != 'D' || data[1] != 'R' || data[2] != 'A' || data[3] != 'C' ||
      data[4] != 'O')
    return false;
  if (data[7] == 0 && data[8] == 0xC8) return false;  // height field: ours, never skipped
  if ((data[9] | (data[10] << 8)) != 0) return true;   // metadata
  if (data[7] != 0) return false;                      // meshes check their counts
  if (size < 15) return false;
  const int64_t points = static_cast<int32_t>(data[11] | (data[12] << 8) | (data[13] << 16) |
                                              (static_cast<uint32_t>(data[14]) << 24));
  return points > (int64_t{1} << 20);
}

}  // namespace fuzz
}  // namespace hfdraco

#endif  // FUZZ_HARNESS_UTIL_H_
