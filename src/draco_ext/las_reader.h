// Reading uncompressed LAS (ASPRS LiDAR exchange format, versions 1.0-1.4) into a Draco point
// cloud. No LAS library is packaged for Debian bookworm; the format is a fixed layout: a public
// header, variable-length records (skipped), then fixed-size point records.
//
// What is read (docs/las_input.md):
//  - positions: X, Y, Z (int32) * scale + offset, minus an origin (below), as float32 POSITION;
//  - RGB (point formats 2, 3, 5, 7, 8, 10): COLOR, 3 x uint8 normalized. LAS colours are 16-bit;
//    if no value of the file exceeds 255 they are 8-bit values stored in 16-bit fields and are
//    kept as they are, otherwise the high byte is taken;
//  - intensity: GENERIC, 1 x uint16, attribute metadata name = "intensity";
//  - classification: GENERIC, 1 x uint8, attribute metadata name = "classification" (the 5-bit
//    class of formats 0-5, the full byte of formats 6-10);
//  - everything else (returns, scan angle, user data, point source, GPS time, NIR, waveform
//    packets, extra bytes) is skipped, and LasReadInfo::notes says so.
// Re-centring: float32 has 24 bits of mantissa, too few for projected coordinates at centimetre
// scale (UTM northing ~5e6 m). The origin is the smallest X, Y, Z integer of the records, put on
// the grid (offset + min * scale), so decoded positions are (integer - min) * scale: multiples of
// the scale, kept exactly by float32 while the extent is below 2^24 steps of the scale. The
// origin is kept in the geometry metadata as a double array `las_origin` and in the notes;
// georeferenced coordinates are decoded position + origin.
//
// LAZ (the compression bits 0x80/0x40 of the point format, or the "laszip encoded" VLR) is
// refused. Bad headers, truncated records and unknown formats are draco::Status errors.
#ifndef DRACO_EXT_LAS_READER_H_
#define DRACO_EXT_LAS_READER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "draco/core/status_or.h"
#include "draco/point_cloud/point_cloud.h"

namespace hfdraco {

// Geometry metadata entry (double array x, y, z) holding the origin subtracted from positions.
inline constexpr char kLasOriginMetadataKey[] = "las_origin";
// Attribute metadata entry naming the GENERIC attributes ("intensity", "classification").
inline constexpr char kLasAttributeNameKey[] = "name";

struct LasReadInfo {
  int version_major = 0;
  int version_minor = 0;
  int point_format = 0;
  int record_length = 0;  // bytes per point record, as in the header
  uint64_t num_points = 0;
  double scale[3] = {0, 0, 0};
  double offset[3] = {0, 0, 0};
  double origin[3] = {0, 0, 0};  // subtracted from every position
  bool has_color = false;
  bool color_16bit = false;  // true: some value > 255, so the high byte was taken
  std::vector<std::string> notes;  // human-readable: what was read, skipped, the origin
};

// Whether `data` starts with the LAS signature "LASF".
bool HasLasSignature(const char *data, size_t size);
// Whether the file at `path` starts with "LASF".
bool FileHasLasSignature(const std::string &path);

// Parses a whole LAS file held in memory. `name` prefixes error messages (e.g. the path).
draco::StatusOr<std::unique_ptr<draco::PointCloud>> ReadLasFromBuffer(const char *data,
                                                                      size_t size,
                                                                      const std::string &name,
                                                                      LasReadInfo *info = nullptr);

// The public header checks of ReadLasFromBuffer (signature, version, sizes, LAZ, point format,
// record length, point count against the file size, scale and offset) without the records, for
// readers that stream them (src/draco_ext/tiles/tile_reader.h). `data` holds the first
// `data_size` bytes of a file of `size` bytes: at least the header, and the VLRs (up to the
// point data offset) for the LAZ check to see them all. Fills `info` except origin, has_color,
// color_16bit and notes (they need the records); the point count may exceed what a Draco
// point cloud holds (ReadLasFromBuffer refuses that).
draco::Status ParseLasHeader(const char *data, size_t data_size, uint64_t size,
                             const std::string &name, LasReadInfo *info,
                             uint64_t *point_data_offset);
// Where RGB starts in a record of `point_format` (0-10), or -1 if the format has none.
int LasRgbOffset(int point_format);

// Reads the LAS file at `path`.
draco::StatusOr<std::unique_ptr<draco::PointCloud>> ReadLasFile(const std::string &path,
                                                                LasReadInfo *info = nullptr);

// The `las_origin` metadata of `pc`, if it has one.
bool GetLasOrigin(const draco::PointCloud &pc, double origin[3]);

}  // namespace hfdraco

#endif  // DRACO_EXT_LAS_READER_H_
