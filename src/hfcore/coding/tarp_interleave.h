// The position section's one arithmetic-coded stream: the tarp passes of all patches,
// interleaved by bit plane, so that any prefix of the stream decodes to a coarser version of
// every patch (docs/bitstream.md section 3.3).
//
// Each patch codes exactly the passes EncodeTarp() codes, with the same decisions and the same
// probabilities (its own tarp state); only the order of the passes of different patches in the
// shared coder differs. Order: bit planes from the highest e_max of any patch down to e_min;
// within a plane first the significance passes of all patches (in patch order), then their
// refinement passes. A patch's own passes stay in their order, so every prefix of the units is
// a prefix of each patch's passes.
//
// Truncation: the decoder knows how many bytes the stream was declared to have. If fewer are
// present, it accepts units while its arithmetic decoder has read no byte beyond those
// present: every decision of an accepted unit then came from real bytes, so the accepted
// passes are exactly what the encoder coded. The rest is dropped (those patches stop earlier).
#ifndef HFCORE_CODING_TARP_INTERLEAVE_H_
#define HFCORE_CODING_TARP_INTERLEAVE_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "hfcore/coding/wavelet.h"
#include "hfcore/status.h"

namespace hf {

// What the position header says about one patch.
struct TarpPlan {
  int max_exponent = 0;  // e_max (meaningful when passes > 0)
  int passes = 0;        // 0..TarpPassCount(max_exponent, min_exponent)
};

// One pass of one patch.
struct TarpUnit {
  uint32_t patch = 0;
  int pass = 0;
};

// The units of `plans` in stream order. Fails on exponents or pass counts out of range.
StatusOr<std::vector<TarpUnit>> InterleavedTarpOrder(const std::vector<TarpPlan> &plans,
                                                     int min_exponent);

// Sum over patches of W * H * passes: the decoder's work (each pass scans the whole grid).
uint64_t TarpCellPasses(const std::vector<const WaveletLayout *> &layouts,
                        const std::vector<TarpPlan> &plans);

// The symbols of every patch's passes scanned so far, kept across EncodeInterleavedTarp calls
// on the same layouts and coefficients: a cut's budget attempts code mostly the same passes
// again, and then only the arithmetic coding is repeated (the scans took seven eighths of a
// stream's encoding CPU). 2 bytes per significance decision and a bit per symbol. A patch is
// scanned again where its layout's or coefficients' address or its e_max differ from the last
// call's: the caller keeps them unchanged while the cache is in use.
class TarpSymbolCache {
 public:
  TarpSymbolCache();
  ~TarpSymbolCache();
  TarpSymbolCache(const TarpSymbolCache &) = delete;
  TarpSymbolCache &operator=(const TarpSymbolCache &) = delete;
  struct Patches;  // tarp_interleave.cc

 private:
  friend StatusOr<std::vector<uint8_t>> EncodeInterleavedTarp(
      const std::vector<const WaveletLayout *> &, const std::vector<const std::vector<double> *> &,
      const std::vector<TarpPlan> &, int, int, TarpSymbolCache *);
  std::unique_ptr<Patches> patches_;
};

// Codes plans[i].passes passes of patch i, whose W x H Mallat coefficients are
// coefficients[i] and whose e_max is plans[i].max_exponent (EncodeTarp's, for the same
// coefficients), into one stream. With `threads` != 1 (<= 0: all cores) each bit plane's
// symbols are found with the patches side by side and then coded in order: the same bytes.
// `cache` (optional): symbols scanned by earlier calls, and kept for later ones; without it
// only a bit plane's symbols are held at a time. The bytes are the same either way.
StatusOr<std::vector<uint8_t>> EncodeInterleavedTarp(
    const std::vector<const WaveletLayout *> &layouts,
    const std::vector<const std::vector<double> *> &coefficients,
    const std::vector<TarpPlan> &plans, int min_exponent, int threads = 1,
    TarpSymbolCache *cache = nullptr);

struct InterleavedTarpDecoding {
  std::vector<std::vector<double>> coefficients;  // per patch: W x H, 0 where not coded
  std::vector<int> passes;                        // decoded per patch (<= plans[i].passes)
  size_t units_planned = 0;
  size_t units_decoded = 0;
};

// What DecodeInterleavedTarp reconstructs of one patch from a whole stream (every planned
// unit present): coefficients of `layout` after the first plan.passes passes, computed from
// the coefficients coded (EncodeTarp's), each on its own without the arithmetic decoding:
// 1.5 * 2^e at the plane e where it became significant, then its refinements, in the
// decoder's floating-point sequence. Into *out (resized; 0 where not coded).
void TarpReconstruction(const WaveletLayout &layout, const std::vector<double> &coefficients,
                        const TarpPlan &plan, std::vector<double> *out);

// Decodes the stream of `declared` bytes of which the first `present` are in `data`. With
// present >= declared every unit is decoded (zeros are read past `declared`). Otherwise units
// are decoded in order while the decoder has read at most `present` bytes and the cell passes
// decoded (TarpCellPasses of the units so far) stay within `max_truncated_cell_passes`.
// Corrupt data decodes to bounded garbage (|c| < 2^(e_max + 1)). The entropy decoding is
// sequential (one stream); the patches' states are set up on up to `threads` threads (<= 0:
// all cores). The result does not depend on `threads`. `buffers` (optional, one per plan):
// vectors whose memory the coefficients are decoded into (moved from; any contents).
StatusOr<InterleavedTarpDecoding> DecodeInterleavedTarp(
    const std::vector<const WaveletLayout *> &layouts, const std::vector<TarpPlan> &plans,
    int min_exponent, const uint8_t *data, size_t present, size_t declared,
    uint64_t max_truncated_cell_passes, int threads = 1,
    std::vector<std::vector<double>> *buffers = nullptr);

}  // namespace hf

#endif  // HFCORE_CODING_TARP_INTERLEAVE_H_
