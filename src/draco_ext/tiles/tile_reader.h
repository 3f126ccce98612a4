// Streaming point input for the tiler: PLY (binary little-endian or ASCII; vertex x/y/z as
// any scalar type, optional red/green/blue uchar) and uncompressed LAS 1.0-1.4 (positions and
// RGB), read in chunks so that the whole file is never in memory.
//
// Positions come out relative to an origin, as double:
//  - LAS: the convention of las_reader.h (offset + the records' smallest integer x scale, per
//    axis; positions are (integer - min) x scale), so float32 keeps the LAS grid exactly. Opening
//    scans the records once for that minimum (and for whether colours are 16-bit).
//  - PLY with float coordinates: origin 0 (positions as stored).
//  - PLY with double coordinates: the floor of the first vertex, so that float32 tiles keep
//    their precision far from 0.
// A NaN or infinite coordinate, a truncated file, or a malformed header is an error naming the
// file (and the point).
#ifndef DRACO_EXT_TILES_TILE_READER_H_
#define DRACO_EXT_TILES_TILE_READER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "draco/core/status.h"
#include "draco/core/status_or.h"

namespace hfdraco {

struct StreamPoint {
  double position[3];  // relative to PointStream::origin()
  uint8_t rgb[3];
};

class PointStream {
 public:
  virtual ~PointStream() = default;
  // Appends up to `max_points` points to `out` (cleared first); an empty `out` is the end.
  virtual draco::Status Read(size_t max_points, std::vector<StreamPoint> *out) = 0;
  // Back to the first point.
  virtual draco::Status Rewind() = 0;

  uint64_t declared_points() const { return declared_points_; }
  bool has_color() const { return has_color_; }
  const double *origin() const { return origin_; }
  // One line: format, point count, what is read.
  const std::string &description() const { return description_; }

 protected:
  uint64_t declared_points_ = 0;
  bool has_color_ = false;
  double origin_[3] = {0, 0, 0};
  std::string description_;
};

// Opens `path`: LAS by the "LASF" signature or the .las extension, else PLY by its "ply"
// magic. Anything else is an error.
draco::StatusOr<std::unique_ptr<PointStream>> OpenPointStream(const std::string &path);

}  // namespace hfdraco

#endif  // DRACO_EXT_TILES_TILE_READER_H_
