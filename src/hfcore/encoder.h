// The height-field encoder: geometry pipeline + coding stages composed into the two byte
// sections of the format (docs/bitstream.md):
//   geometry section  = stream header, patch headers (frames), support masks;
//   position section  = per-patch pass counts, one tarp stream interleaving all patches.
// Encoding runs in two steps so that a caller (the Draco method) can spend a file-level
// budget: PrepareHeightField() does everything that does not depend on the rate (partition,
// resampling, masks, wavelet transform, full embedded streams with their R-D points), then
// AllocatePositions() cuts the streams for a target and can be called repeatedly.
#ifndef HFCORE_ENCODER_H_
#define HFCORE_ENCODER_H_

#include <cstdint>
#include <vector>

#include "hfcore/coding/syntax.h"
#include "hfcore/coding/tarp_encoder.h"
#include "hfcore/coding/tarp_interleave.h"
#include "hfcore/coding/wavelet.h"
#include "hfcore/decoder.h"
#include "hfcore/geometry/height_field_builder.h"
#include "hfcore/patch.h"
#include "hfcore/status.h"

namespace hf {

struct CodecOptions {
  HeightFieldOptions geometry;
  WaveletMode wavelet = WaveletMode::kShapeAdaptive;
  int wavelet_levels = kDefaultWaveletLevels;
  int origin_bits = 16;    // per origin coordinate, over 3x the bounding box
  int rotation_bits = 14;  // per quaternion component
  int cell_mantissa_bits = 12;  // of the cell sizes (0..12; at 4, sizes are within 3 %)
  // Finest bit plane coded: threshold 2^floor(log2(finest_threshold * d_B)).
  double finest_threshold = 1.0 / (1 << 20);
  // Resampled points lie on the MLS surface S(P) of the input, but the surface they define,
  // S(P^), is S(P) smoothed once more. Each iteration moves every height by the offset that
  // cancels that bias to first order, so that S(P^) matches S(P) (0 = off).
  int precompensation_iterations = 1;
};

// Everything that does not depend on the rate target.
struct PreparedHeightField {
  StreamHeader stream;
  std::vector<PatchHeader> headers;  // per patch, quantized frames
  PatchSet patches;                  // dequantized frames, final masks, resampled heights
  std::vector<WaveletLayout> layouts;
  std::vector<TarpEncoding> encodings;  // full embedded stream of every patch (R-D points)
  std::vector<std::vector<double>> coefficients;  // per patch, what the streams code
  std::vector<uint8_t> geometry_section;
  // Bits of the geometry section by part (paper Table 1: header, plane parameters, masks).
  size_t stream_header_bits = 0;
  size_t patch_header_bits = 0;
  size_t mask_bits = 0;
  HeightFieldReport geometry_report;
  size_t input_points = 0;
  size_t resampled_points = 0;
  double bbox_diagonal = 0;
  double wavelet_seconds = 0, tarp_seconds = 0, mask_seconds = 0, precompensation_seconds = 0;
  int threads = 0;  // the options' (<= 0: all cores), for the stream encodes of its cuts
};

StatusOr<PreparedHeightField> PrepareHeightField(const PointList &points,
                                                 const PointList *normals,
                                                 const CodecOptions &options);

// A field's wavelet layouts and coefficients follow from its masks, heights and headers: a
// field held for later (the grid search's best candidates) drops them, 9 bytes per grid cell
// and more, and gets them back before it is coded, the same to the bit (RestoreTransforms
// does nothing where they are there).
void ReleaseTransforms(PreparedHeightField *prepared);
Status RestoreTransforms(PreparedHeightField *prepared, int threads);

// Bits a patch costs whatever its heights: its header (frame) and its mask.
double PatchSideBits(const PreparedHeightField &prepared, size_t patch);

// The same prepared field without the flagged patches (their points are left to the point
// layer): headers, masks and the geometry section are rewritten, the streams kept.
StatusOr<PreparedHeightField> DropPatches(const PreparedHeightField &prepared,
                                          const std::vector<uint8_t> &drop);

// Per patch, the wavelet levels (1 to the stream's) whose embedded stream costs least at the
// price of a bit `lambda` (bits per unit of distortion, PositionSection::lambda): the least
// 8 * bytes + lambda * distortion over its truncation points, plus the header bits that name
// the levels. Returns the field recoded with them (syntax version 5's per-patch levels) if
// any patch changes, else a copy; `changed` receives how many patches did.
StatusOr<PreparedHeightField> ChooseWaveletLevels(const PreparedHeightField &prepared,
                                                  double lambda, int threads, size_t *changed);

struct RateTarget {
  enum class Kind {
    kSectionBytes,      // the position section must fit in `value` bytes
    kMeanSquaredError,  // mean squared height error per resampled point at most `value`
    kLossless,          // every pass (the finest bit plane) of every patch
  };
  Kind kind = Kind::kLossless;
  double value = 0;
  // kSectionBytes: what the section took beyond its allocation's budget at an earlier cut of
  // the same field (PositionSection::overhead_bytes), if known (>= 0). The budget is then
  // aimed just below the target at once: the overhead (the headers, and the one interleaved
  // stream against the patches' separate ones) hardly changes between nearby budgets, so most
  // cuts take one stream encode instead of two to six.
  double overhead_hint = -1;
};

struct PositionSection {
  std::vector<WaveletStreamHeader> streams;  // per patch
  std::vector<uint8_t> bytes;                // the whole section
  size_t stream_header_bits = 0;             // the position header (padded)
  size_t wavelet_bytes = 0;                  // the interleaved tarp stream
  double distortion = 0;                     // sum of squared height errors (encoder's count)
  // Bits per unit of squared height error at the cut (rate_allocation.h); 0 when every pass
  // is coded or nothing beyond the cheapest points.
  double lambda = 0;
  bool target_met = true;
  // kSectionBytes: bytes of the section beyond its allocation's budget (RateTarget), and how
  // many interleaved streams the search encoded to find it.
  double overhead_bytes = 0;
  int stream_encodes = 1;
};

StatusOr<PositionSection> AllocatePositions(const PreparedHeightField &prepared,
                                            const RateTarget &target);

// Writes the position header and the interleaved stream (tarp_interleave.h) of the given
// pass counts (point indices into each patch's TarpEncoding::points), on the field's threads.
// `symbols` (optional): the passes scanned by earlier calls on the same, unchanged field.
StatusOr<PositionSection> AssemblePositionSection(const PreparedHeightField &prepared,
                                                  const std::vector<size_t> &chosen_points,
                                                  TarpSymbolCache *symbols = nullptr);

// The points DecodePositionSection gives for `section` (written whole for `prepared`) with
// `geometry` parsed from prepared's geometry section, and their heights in `geometry`: from
// the coefficients the passes reconstruct (TarpReconstruction), patches in parallel, not by
// decoding the one stream in order. *consumed: the section's size, as the decoder's.
StatusOr<PointList> ReconstructPositionSection(const PreparedHeightField &prepared,
                                               const PositionSection &section,
                                               GeometrySection *geometry, size_t *consumed,
                                               int threads);

}  // namespace hf

#endif  // HFCORE_ENCODER_H_
