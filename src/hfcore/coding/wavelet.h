// Separable CDF 9/7 wavelet transform (lifting) of a height field over an irregular support
// mask, in two variants:
//
// * kShapeAdaptive (default; Li & Li 2000): at every level each contiguous in-mask run of a
//   row, then of a column, is transformed on its own with whole-sample symmetric extension at
//   its own ends. Even/odd (low/high) classes follow the parity of the GLOBAL position on the
//   level's grid, so the mask goes to the subband domain by the lazy wavelet (a sample at
//   position p lands at p/2 in the low band if p is even, at ceil(n/2) + p/2 in the high band
//   if p is odd) and the coefficient count equals the masked pixel count. A run of length 1 is
//   a DC signal: at an even position it goes to the low band times sqrt(2) (the low band's DC
//   gain, so it matches neighbouring low-pass values at the next level); at an odd position
//   the lazy-wavelet rule puts it in the high band, where it is stored unscaled so that its
//   synthesis has unit norm (no low-pass consistency to keep there). Both are exactly
//   invertible.
// * kZeroPadding (the paper's variant): heights outside the mask are set to zero and the full
//   rectangle is transformed (symmetric extension at the rectangle's ends). The coefficients
//   to code are exactly those whose synthesis function reaches a masked pixel (computed by
//   propagating the mask backwards through the inverse lifting steps); dropping all others
//   leaves the reconstruction inside the mask unchanged, so coding the coded set losslessly
//   reconstructs the masked heights perfectly.
//
// Normalization: the low band has DC gain sqrt(2) and the high band Nyquist gain sqrt(2)
// (the JPEG 2000 lifting factor K = 1.2302 becomes sqrt(2)/K on the low band and K/sqrt(2) on
// the high band). The 1-D synthesis functions then have norms 0.991 (low) and 1.020 (high),
// so a squared error in the coefficient domain is within a few percent of the squared error it
// causes in the height domain.
//
// Levels: up to max_levels; a level transforms rows only if the current low-band width is
// >= 2 and columns only if its height is >= 2, and the decomposition stops once both are 1.
// Coefficients are stored in the usual Mallat layout in the W x H array.
#ifndef HFCORE_CODING_WAVELET_H_
#define HFCORE_CODING_WAVELET_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hfcore/status.h"

namespace hf {

enum class WaveletMode : uint8_t { kShapeAdaptive = 0, kZeroPadding = 1 };

// HL = high-pass along x (rows), low-pass along y; LH the converse.
enum class SubbandOrientation : uint8_t { kLL = 0, kHL = 1, kLH = 2, kHH = 3 };

constexpr int kDefaultWaveletLevels = 4;
constexpr int kMaxWaveletLevelCount = 16;

// A rectangle of the Mallat layout holding one subband.
struct Subband {
  int level = 0;  // 1 = finest detail level; the LL band carries the number of levels
  SubbandOrientation orientation = SubbandOrientation::kLL;
  int x0 = 0, y0 = 0, width = 0, height = 0;
};

// The region a level transforms (its low band so far) and which passes it runs.
struct WaveletLevel {
  int width = 0, height = 0;
  bool rows = false, columns = false;
};

// Everything both sides derive from (mask, W, H, mode, levels); the decoder builds it from the
// decoded mask.
struct WaveletLayout {
  int width = 0, height = 0;
  WaveletMode mode = WaveletMode::kShapeAdaptive;
  std::vector<WaveletLevel> levels;       // levels actually applied, finest first
  std::vector<uint8_t> pixel_mask;        // W x H, 0/1: the support in the height domain
  std::vector<uint8_t> coefficient_mask;  // W x H, 0/1: Mallat positions that are coded
  size_t num_coefficients = 0;            // ones in coefficient_mask
  std::vector<Subband> subbands;          // coding order: LL, then coarsest to finest
  std::vector<uint8_t> subband_index;     // W x H: index into `subbands` of each position
  // kShapeAdaptive only: the mask seen by each 1-D pass, 2 per level (before rows, before
  // columns), each over its level's region only (levels[l].width x height, row by row); the
  // first is left empty (it is pixel_mask), the mask after the last is coefficient_mask.
  std::vector<std::vector<uint8_t>> pass_masks;
};

// Number of levels the transform applies to a width x height grid when asked for max_levels
// (0 for an empty grid).
int EffectiveWaveletLevels(int width, int height, int max_levels);

// `mask`: W x H row-major, nonzero = inside. Fails on inconsistent sizes or bad levels/mode.
StatusOr<WaveletLayout> MakeWaveletLayout(const std::vector<uint8_t> &mask, int width, int height,
                                          WaveletMode mode, int max_levels = kDefaultWaveletLevels);

// In place: W x H heights (values outside the mask are ignored) -> W x H coefficients in the
// Mallat layout, zero outside coefficient_mask.
Status ForwardWavelet(const WaveletLayout &layout, std::vector<double> *values);

// In place: W x H coefficients (values outside coefficient_mask are ignored) -> W x H heights,
// zero outside pixel_mask. Linear, so it also maps coefficient errors to height errors.
Status InverseWavelet(const WaveletLayout &layout, std::vector<double> *values);

}  // namespace hf

#endif  // HFCORE_CODING_WAVELET_H_
