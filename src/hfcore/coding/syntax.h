// Bitstream syntax of the height-field method: one plain struct per syntax unit, each with a
// Write and a Parse function that mirror each other. The byte layout is specified in
// docs/bitstream.md; the limits below (kMax*) are part of that specification: a parser
// rejects any value beyond them before allocating or looping.
#ifndef HFCORE_CODING_SYNTAX_H_
#define HFCORE_CODING_SYNTAX_H_

#include <array>
#include <cstdint>
#include <vector>

#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/wavelet.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

// 2: one interleaved tarp stream for all patches (docs/bitstream.md section 3).
// 3: the cell size's precision is set per stream (cell_mantissa_bits) and its exponent is coded
//    relative to a stream-wide base, so that low rates can spend fewer bits on frames. Version 2
//    streams (12 mantissa bits, absolute 8-bit exponents) are still read.
// 4: a point layer follows the geometry section (PointLayerHeader below): the points that no
//    patch carries. Versions 2 and 3 have none.
// 5: wavelet levels may be set per patch (StreamHeader::per_patch_levels, PatchHeader::
//    wavelet_levels): the rate allocation gives small grids at low rates fewer levels.
// 6: patch origins are coded per axis from the patches' smallest one, in the bits their range
//    needs (StreamHeader::origin_base, origin_axis_bits), not in origin_bits each over a box
//    three times the largest extent: the same origins in 5-12 bits less per patch.
constexpr uint8_t kHeightFieldSyntaxVersion = 6;
constexpr uint8_t kFirstVersionWithPointLayer = 4;
constexpr uint8_t kFirstVersionWithPatchLevels = 5;
constexpr uint8_t kFirstVersionWithOriginRanges = 6;
constexpr uint8_t kOldestReadableSyntaxVersion = 2;
constexpr int kMaxCellMantissaBits = 12;

// Resource caps (docs/bitstream.md, "Limits").
constexpr uint32_t kMaxPatches = 1u << 20;
constexpr uint32_t kMaxGridSide = 1u << 15;       // grid width or height, cells
constexpr uint64_t kMaxTotalCells = 1ull << 27;   // sum of W*H over all patches
constexpr int kMaxWaveletLevels = 8;
// e_max - e_min + 1. With at most 52 planes every reconstruction (1.5 T plus the refinement
// steps down to 2^(e_min - 1)) is exact in binary64, so |c| < 2^(e_max + 1) always holds.
constexpr int kMaxBitplanes = 52;
constexpr uint32_t kMaxPassesPerPatch = 2 * kMaxBitplanes - 1;
// Decoding time and memory grow with the grid cells (W*H) and, for the heights, with cells
// times coding passes, not with the bytes that carry them (a decoder reads zeros past the end
// of an arithmetic-coded stream). These ratios tie both to bytes actually present; real scans
// stay below 1/6 and 1/10 of them (38-172 cells per mask byte, at most ~820 cell passes per
// byte), and where a file would break them (a large, perfectly rectangular mask) the encoder
// pads the stream with zero bytes, which decode as the zeros a decoder reads past the end.
constexpr uint64_t kMaxCellsPerMaskByte = 1024;   // sum W*H <= this * mask bytes
constexpr uint64_t kMaxCellPassesPerByte = 8192;  // sum W*H*passes <= this * (mask + stream)
// The point layer: a decoder spends time and memory per point, and a run of zero bytes can
// describe many (a full block of cells costs no bits), so the count is tied to the bytes too;
// the encoder pads where a layer would break the ratio.
constexpr uint32_t kMaxLayerPoints = 1u << 26;
constexpr uint64_t kMaxLayerPointsPerByte = 64;
constexpr int kMaxLayerAxisBits = 31;

// Fewest mask bytes, and fewest position-stream bytes, the caps allow.
uint64_t MinMaskBytes(uint64_t total_cells);
uint64_t MinPositionStreamBytes(uint64_t cell_passes, uint64_t mask_bytes);

// Start of the geometry section: everything global.
struct StreamHeader {
  uint8_t version = kHeightFieldSyntaxVersion;
  WaveletMode wavelet = WaveletMode::kShapeAdaptive;
  uint8_t wavelet_levels = 4;          // per patch: min(this, what the grid allows)
  // Version 5: every patch header names its own levels (at most wavelet_levels).
  bool per_patch_levels = false;
  std::array<float, 3> box_min = {0, 0, 0};  // origins are coded relative to this corner
  int8_t origin_exponent = 0;          // origin quantum = 2^origin_exponent
  uint8_t origin_bits = 16;            // bits per quantized origin coordinate (1..31)
  // Version 6: a patch's origin on axis a is origin_base[a] plus a value of
  // OriginAxisBits(a) bits (FitOriginRanges sets both from the patches); before, origin_bits
  // bits from 0. Axis bits above origin_bits act as origin_bits.
  std::array<uint32_t, 3> origin_base = {0, 0, 0};
  std::array<uint8_t, 3> origin_axis_bits = {31, 31, 31};
  uint8_t rotation_bits = 14;          // bits per quantized quaternion component (4..24)
  int8_t height_min_exponent = 0;      // finest bit plane: threshold 2^height_min_exponent
  // Version 3: bits of the cell sizes' mantissas (0..12) and the exponent they are coded from.
  uint8_t cell_mantissa_bits = kMaxCellMantissaBits;
  int8_t cell_exponent_base = 0;
  uint32_t num_patches = 0;
};
void WriteStreamHeader(const StreamHeader &h, BitWriter *w);
Status ParseStreamHeader(BitReader *r, StreamHeader *h);

// Per patch: its frame (base plane, grid) in quantized form.
struct PatchHeader {
  std::array<uint32_t, 3> origin = {0, 0, 0};  // grid corner = box_min + origin * 2^origin_exponent
  // Unit quaternion, "smallest three" form: the component of largest magnitude (index
  // `rotation_largest` in w,x,y,z order, made positive) is implied; the other three, in
  // w,x,y,z order, are stored as round(c * sqrt(2) * (2^(rotation_bits-1) - 1)).
  uint8_t rotation_largest = 0;
  std::array<int32_t, 3> rotation = {0, 0, 0};
  // cell size = (2^m + mantissa) * 2^(cell_exponent - m), m = cell_mantissa_bits, mantissa < 2^m
  uint16_t cell_mantissa = 0;
  int8_t cell_exponent = 0;
  uint32_t width = 0, height = 0;  // grid size in cells, 1..kMaxGridSide
  // Levels of this patch's transform (then min'd with what the grid allows); coded only where
  // the stream header has per_patch_levels, else the stream's wavelet_levels.
  uint8_t wavelet_levels = 4;
};
void WritePatchHeader(const StreamHeader &s, const PatchHeader &h, BitWriter *w);
// The levels a patch's transform is asked for: its own where the stream has per_patch_levels.
inline int PatchWaveletLevels(const StreamHeader &s, const PatchHeader &h) {
  return s.per_patch_levels ? h.wavelet_levels : s.wavelet_levels;
}
Status ParsePatchHeader(const StreamHeader &s, BitReader *r, PatchHeader *h);
// Bits of a patch origin's coordinate on axis a, and the value they are added to.
int OriginAxisBits(const StreamHeader &s, int a);
uint32_t OriginBase(const StreamHeader &s, int a);
// Version 6: origin_base and origin_axis_bits just cover the origins of `headers` (every
// origin then costs the bits of the patches' range on each axis). Earlier versions: no-op.
void FitOriginRanges(const std::vector<PatchHeader> &headers, StreamHeader *s);

// Per patch, in the position section: where its embedded wavelet stream stops.
struct WaveletStreamHeader {
  int8_t max_exponent = 0;   // coarsest bit plane 2^max_exponent (meaningful if passes > 0)
  uint32_t passes = 0;       // coding passes included (0 = heights all zero)
};
void WriteWaveletStreamHeader(const StreamHeader &s, const WaveletStreamHeader &h, BitWriter *w);
Status ParseWaveletStreamHeader(const StreamHeader &s, BitReader *r, WaveletStreamHeader *h);

// Start of the position section: every patch's stream header, then the length of the one
// arithmetic-coded stream that interleaves all patches' passes (tarp_interleave.h).
struct PositionHeader {
  std::vector<WaveletStreamHeader> patches;
  uint32_t stream_bytes = 0;
};
// Writes patches.size() headers; the parser reads `num_patches` of them.
void WritePositionHeader(const StreamHeader &s, const PositionHeader &h, BitWriter *w);
Status ParsePositionHeader(const StreamHeader &s, uint32_t num_patches, BitReader *r,
                           PositionHeader *h);

// The colour section (the height-field colour coder's data, docs/bitstream.md section 3.5):
// three planes per patch (Y', Cb, Cr, patch order) coded like the heights on the patch's
// mask, the point layer's colours on their own, then the planes' tarp streams: version 2
// (written) has one per channel, each interleaving that channel's plane of every patch, so
// that a decoder can run the three at once; version 1 (still read) had one of all planes.
constexpr uint8_t kColourSyntaxVersion = 2;
constexpr uint8_t kColourSyntaxVersionOneStream = 1;
constexpr int kMaxColourLayerStepExponent = 8;  // layer colours quantized in steps of 2^0..2^8
struct ColourHeader {
  uint8_t version = kColourSyntaxVersion;
  int8_t min_exponent = -1;                 // finest bit plane of every plane: 2^min_exponent
  std::vector<WaveletStreamHeader> planes;  // 3 per patch
  // Only when the point layer has points: its colours' step exponent and stream length.
  uint8_t layer_step_exponent = 0;
  uint32_t layer_bytes = 0;
  // The tarp streams' lengths, in stream order: version 2 three (Y', Cb, Cr), version 1 one.
  std::vector<uint32_t> stream_bytes = std::vector<uint32_t>(3, 0);
};
// Which planes (indices into ColourHeader::planes) tarp stream `stream` of a header of
// `version` interleaves, in their order in the stream, for `num_patches` patches.
std::vector<size_t> ColourStreamPlanes(uint8_t version, size_t stream, size_t num_patches);
// Writes planes.size() plane headers; the parser reads 3 * num_patches of them.
void WriteColourHeader(const ColourHeader &h, bool has_layer, BitWriter *w);
Status ParseColourHeader(uint32_t num_patches, bool has_layer, BitReader *r, ColourHeader *h);

// Version 4, after the geometry section: points coded on their own, on a grid of cells of
// side 2^step_exponent whose corner is box_min + origin * 2^step_exponent, 2^bits[a] cells
// along axis a; a point decodes to the centre of its cell. The kd-tree of split counts that
// places them (point_layer_encoder.h) takes the `stream_bytes` after this header.
struct PointLayerHeader {
  uint32_t count = 0;  // 0: the layer is empty and nothing else follows
  int8_t step_exponent = 0;
  std::array<int32_t, 3> origin = {0, 0, 0};
  std::array<uint8_t, 3> bits = {0, 0, 0};  // 0..kMaxLayerAxisBits
  uint32_t stream_bytes = 0;
};
void WritePointLayerHeader(const PointLayerHeader &h, BitWriter *w);
Status ParsePointLayerHeader(BitReader *r, PointLayerHeader *h);

// The decoded frame of a patch, as the decoder (and therefore the encoder's resampler) uses
// it. Computed from the quantized fields with +, -, *, / and sqrt only, so that every
// IEEE-754 platform reconstructs the same bits.
struct DecodedFrame {
  Vec3 origin = Vec3::Zero();
  Vec3 axis_u = Vec3::UnitX(), axis_v = Vec3::UnitY(), normal = Vec3::UnitZ();
  double cell_size = 0;
  uint32_t width = 0, height = 0;
};
DecodedFrame DequantizeFrame(const StreamHeader &s, const PatchHeader &h);

// Encoder side: the closest quantized frame to (origin, u, v, n, cell size). u, v, n must be
// a right-handed orthonormal basis. Fails if the origin falls outside the quantizable range.
Status QuantizeFrame(const StreamHeader &s, const Vec3 &origin, const Vec3 &u, const Vec3 &v,
                     const Vec3 &n, double cell_size, uint32_t width, uint32_t height,
                     PatchHeader *out);

}  // namespace hf

#endif  // HFCORE_CODING_SYNTAX_H_
