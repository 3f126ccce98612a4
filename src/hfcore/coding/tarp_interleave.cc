#include "hfcore/coding/tarp_interleave.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "hfcore/coding/arithmetic_decoder.h"
#include "hfcore/coding/arithmetic_encoder.h"
#include "hfcore/coding/grid.h"
#include "hfcore/coding/tarp_model.h"
#include "hfcore/heap.h"
#include "hfcore/parallel.h"

namespace hf {
namespace {

Status CheckLayouts(const std::vector<const WaveletLayout *> &layouts,
                    const std::vector<TarpPlan> &plans, const char *what) {
  if (layouts.size() != plans.size())
    return InvalidArgument(std::string(what) + ": one layout per plan needed");
  for (const WaveletLayout *layout : layouts) {
    if (layout == nullptr) return InvalidArgument(std::string(what) + ": missing layout");
    HF_RETURN_IF_ERROR(
        ValidateGrid(layout->width, layout->height, layout->coefficient_mask.size(), what));
    if (layout->pixel_mask.size() != layout->coefficient_mask.size() ||
        layout->subband_index.size() != layout->coefficient_mask.size()) {
      return InvalidArgument(std::string(what) + ": layout was not made by MakeWaveletLayout");
    }
  }
  return Status::Ok();
}

size_t Cells(const WaveletLayout &layout) { return layout.coefficient_mask.size(); }

}  // namespace

StatusOr<std::vector<TarpUnit>> InterleavedTarpOrder(const std::vector<TarpPlan> &plans,
                                                     int min_exponent) {
  bool any = false;
  int top = min_exponent;
  size_t total = 0;
  for (const TarpPlan &plan : plans) {
    if (plan.passes < 0) return InvalidArgument("InterleavedTarpOrder: negative pass count");
    if (plan.passes == 0) continue;
    HF_RETURN_IF_ERROR(
        tarp_internal::ValidateExponents(plan.max_exponent, min_exponent, "InterleavedTarpOrder"));
    const int available = TarpPassCount(plan.max_exponent, min_exponent);
    if (plan.passes > available) {
      return CorruptData("InterleavedTarpOrder: " + std::to_string(plan.passes) +
                         " passes, bit planes " + std::to_string(plan.max_exponent) + " to " +
                         std::to_string(min_exponent) + " have " + std::to_string(available));
    }
    top = any ? std::max(top, plan.max_exponent) : plan.max_exponent;
    any = true;
    total += static_cast<size_t>(plan.passes);
  }
  std::vector<TarpUnit> order;
  if (!any) return order;
  order.reserve(total);
  for (int e = top; e >= min_exponent; --e) {
    for (size_t i = 0; i < plans.size(); ++i) {  // significance passes at plane e
      const TarpPlan &p = plans[i];
      if (p.passes == 0 || e > p.max_exponent) continue;
      const int pass = e == p.max_exponent ? 0 : 2 * (p.max_exponent - e) - 1;
      if (pass < p.passes) order.push_back({static_cast<uint32_t>(i), pass});
    }
    for (size_t i = 0; i < plans.size(); ++i) {  // refinement passes at plane e
      const TarpPlan &p = plans[i];
      if (p.passes == 0 || e >= p.max_exponent) continue;
      const int pass = 2 * (p.max_exponent - e);
      if (pass < p.passes) order.push_back({static_cast<uint32_t>(i), pass});
    }
  }
  return order;
}

uint64_t TarpCellPasses(const std::vector<const WaveletLayout *> &layouts,
                        const std::vector<TarpPlan> &plans) {
  uint64_t total = 0;
  for (size_t i = 0; i < layouts.size() && i < plans.size(); ++i) {
    if (layouts[i] != nullptr && plans[i].passes > 0)
      total += static_cast<uint64_t>(Cells(*layouts[i])) * static_cast<uint64_t>(plans[i].passes);
  }
  return total;
}

namespace {

// The state of one patch's passes, for the decoder and EncodeInterleavedTarp alike:
// tarp_model.h's CodingState and SignificanceContexts (the same model, so the same
// probabilities as EncodeTarp / DecodeTarp), scanned by the passes below, which
// give every symbol the probability SignificancePass / RefinementPass give it but skip the
// work whose results no symbol reads.
struct PatchDecoder {
  tarp_internal::CodingState state{0};
  std::unique_ptr<tarp_internal::SignificanceContexts> contexts;
  // Per subband: coded positions not yet significant.
  std::vector<uint32_t> pending;
  // Per subband row (band b's rows from first_span[b]): the columns from its first to past its
  // last coded position, relative to the band.
  std::vector<uint32_t> first_span;
  std::vector<std::pair<int, int>> spans;
  // The positions significant before the last significance pass, in scan order: what the
  // refinement pass of the same plane refines (RefinementPass: significant at a plane above).
  std::vector<uint32_t> refine;
};

// Sets up the state of one patch: zero coefficients (in `buffer`'s memory where given, which
// is then moved from), and for a patch with passes the tarp state.
void InitDecoder(const WaveletLayout &layout, const TarpPlan &plan, PatchDecoder *decoder,
                 std::vector<double> *buffer) {
  PatchDecoder &d = *decoder;
  // CodingState::since stays empty: the refinement list replaces it.
  if (buffer != nullptr) d.state.reconstruction = std::move(*buffer);
  d.state.reconstruction.assign(Cells(layout), 0.0);
  if (plan.passes <= 0) return;
  d.state.significant.assign(Cells(layout), 0);
  d.contexts = std::make_unique<tarp_internal::SignificanceContexts>(layout);
  d.pending.assign(layout.subbands.size(), 0);
  d.first_span.assign(layout.subbands.size(), 0);
  d.spans.clear();
  for (size_t b = 0; b < layout.subbands.size(); ++b) {
    const Subband &band = layout.subbands[b];
    d.first_span[b] = static_cast<uint32_t>(d.spans.size());
    uint32_t count = 0;
    for (int y = band.y0; y < band.y0 + band.height; ++y) {
      const uint8_t *coded = layout.coefficient_mask.data() +
                             static_cast<size_t>(y) * layout.width + band.x0;
      int first = band.width, last = -1;
      for (int c = 0; c < band.width; ++c) {
        if (coded[c] == 0) continue;
        ++count;
        first = std::min(first, c);
        last = c;
      }
      d.spans.emplace_back(last < 0 ? 0 : first, last + 1);
    }
    d.pending[b] = count;
  }
}

// The decoder's states of the patches, set up in parallel (each touches its own only).
std::vector<PatchDecoder> MakeDecoders(const std::vector<const WaveletLayout *> &layouts,
                                       const std::vector<TarpPlan> &plans, int threads,
                                       std::vector<std::vector<double>> *buffers) {
  std::vector<PatchDecoder> decoders(plans.size());
  ParallelForRange(plans.size(), threads, 8, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i)
      InitDecoder(*layouts[i], plans[i], &decoders[i], buffers ? &(*buffers)[i] : nullptr);
  });
  return decoders;
}

// Reused across passes: tarp's column estimates and a row's decisions, as wide as the widest
// grid that has passes.
struct PassScratch {
  PassScratch() = default;
  PassScratch(const std::vector<const WaveletLayout *> &layouts,
              const std::vector<TarpPlan> &plans) {
    int widest = 0;
    for (size_t i = 0; i < layouts.size(); ++i) {
      if (plans[i].passes > 0) widest = std::max(widest, layouts[i]->width);
    }
    Fit(widest);
  }
  // At least `width` wide (a pass reads only its bands' widths).
  void Fit(int width) {
    if (p2.size() >= static_cast<size_t>(width)) return;
    p2.resize(static_cast<size_t>(width));
    row_significance.resize(static_cast<size_t>(width));
  }
  std::vector<double> p2;
  std::vector<uint8_t> row_significance;
};

// tarp_internal::SignificancePass for the decoder (same floating-point sequence for every
// estimate a symbol uses). Also lists the positions already significant (for the refinement
// pass of this plane), and leaves a subband as soon as it has no position left to code: the
// estimates past that point reach no symbol.
template <typename Code>
void DecodeSignificancePass(const WaveletLayout &layout, PatchDecoder *d, PassScratch *scratch,
                            Code code) {
  using tarp_internal::kAlpha;
  using tarp_internal::kBeta;
  const uint8_t *coded = layout.coefficient_mask.data();
  uint8_t *significant = d->state.significant.data();
  std::vector<uint32_t> &refine = d->refine;
  refine.clear();
  double *p2 = scratch->p2.data();
  uint8_t *row_significance = scratch->row_significance.data();
  const tarp_internal::SignificanceContexts &contexts = *d->contexts;
  for (size_t b = 0; b < layout.subbands.size(); ++b) {
    const Subband &band = layout.subbands[b];
    const int y_end = band.y0 + band.height;
    uint32_t remaining = d->pending[b];  // to visit in this pass
    const int32_t *parent_columns = contexts.ParentColumns(b);  // null for the LL band
    uint32_t newly = 0;
    int y = band.y0, c = 0;  // where the estimates stop being needed
    if (remaining > 0) {
      std::fill(p2, p2 + band.width, 0.0);
      const std::pair<int, int> *spans = d->spans.data() + d->first_span[b];
      for (; y < y_end; ++y) {
        const size_t row = static_cast<size_t>(y) * layout.width + band.x0;
        double p1 = 0.0;
        int last_significant = -1;  // of the row's coded positions
        const int32_t parent_row = contexts.ParentRowOffset(b, y - band.y0);
        // No coded position before the span's start or after its end: the estimates only
        // decay and collect there, without branches.
        const int span_begin = spans[y - band.y0].first, span_end = spans[y - band.y0].second;
        for (c = 0; c < span_begin; ++c) p2[c] = p1 + kAlpha * p2[c];
        for (c = span_begin; c < span_end; ++c) {
          const size_t index = row + c;
          if (!coded[index]) {
            p2[c] = p1 + kAlpha * p2[c];
            continue;
          }
          bool is_significant = significant[index] != 0;
          if (is_significant) {
            refine.push_back(static_cast<uint32_t>(index));
          } else {
            const double probability = kAlpha * (p1 + p2[c]);
            const int32_t parent = parent_columns ? parent_row + parent_columns[c] : -1;
            is_significant = code(index, b, parent, probability);
            if (is_significant) {
              significant[index] = 1;
              ++newly;
            }
            if (--remaining == 0) break;
          }
          const double v = is_significant ? 1.0 : 0.0;
          row_significance[c] = is_significant;
          if (is_significant) last_significant = c;
          p1 = kAlpha * p1 + kBeta * v;
          p2[c] = p1 + kAlpha * p2[c];
        }
        if (remaining == 0) {
          ++c;  // the rest of this row, then the rows below, only feed the refinement list
          break;
        }
        for (c = span_end; c < band.width; ++c) p2[c] = p1 + kAlpha * p2[c];
        // Right of the row's last significant position p3 is 0 and adds 0 to p2 (>= 0): start
        // there.
        double p3 = 0.0;
        for (int k = last_significant; k >= 0; --k) {
          p2[k] += kAlpha * p3;
          if (coded[row + k]) p3 = kAlpha * p3 + kBeta * (row_significance[k] ? 1.0 : 0.0);
        }
      }
    }
    // Past the last position coded: the significant ones, in scan order.
    for (; y < y_end; ++y, c = 0) {
      const size_t row = static_cast<size_t>(y) * layout.width + band.x0;
      for (; c < band.width; ++c) {
        if (coded[row + c] && significant[row + c]) {
          // Those that became significant in this pass were coded before the stop.
          refine.push_back(static_cast<uint32_t>(row + c));
        }
      }
    }
    d->pending[b] -= newly;
  }
}

// Decodes order[0, limit). With `check`, stops before a unit that would pass the cell-pass
// budget and after one that made the decoder read beyond `present`; returns the number of
// units accepted (the states then hold garbage for the patch of the first rejected unit).
size_t DecodeUnits(const std::vector<const WaveletLayout *> &layouts,
                   const std::vector<TarpPlan> &plans, const std::vector<TarpUnit> &order,
                   size_t limit, const uint8_t *data, size_t size, bool check, size_t present,
                   uint64_t max_cell_passes, std::vector<PatchDecoder> *decoders) {
  ArithmeticDecoder decoder(data, size);
  PassScratch scratch(layouts, plans);
  uint64_t cell_passes = 0;
  for (size_t u = 0; u < limit; ++u) {
    const TarpUnit &unit = order[u];
    const WaveletLayout &layout = *layouts[unit.patch];
    if (check) {
      cell_passes += Cells(layout);
      if (cell_passes > max_cell_passes) return u;
    }
    PatchDecoder &d = (*decoders)[unit.patch];
    tarp_internal::CodingState &state = d.state;
    tarp_internal::SignificanceContexts &contexts = *d.contexts;
    const tarp_internal::PassInfo info =
        tarp_internal::PassAt(unit.pass, plans[unit.patch].max_exponent);
    const double threshold = std::ldexp(1.0, info.exponent);
    if (info.refinement) {
      // Right after this patch's significance pass of the same plane (InterleavedTarpOrder),
      // which listed the positions to refine.
      double *reconstruction = state.reconstruction.data();
      const double half = 0.5 * threshold;
      for (const uint32_t index : d.refine) {
        const double magnitude = std::fabs(reconstruction[index]);
        const bool up = decoder.DecodeBit(kProbabilityHalf);
        const double refined = up ? magnitude + half : magnitude - half;
        reconstruction[index] = reconstruction[index] < 0 ? -refined : refined;
      }
    } else {
      const uint8_t *significant_now = state.significant.data();
      DecodeSignificancePass(layout, &d, &scratch,
                             [&](size_t index, size_t band, int32_t parent, double probability) {
                               const bool significant =
                                   decoder.DecodeBit(contexts.ProbabilityWithParent(
                                       band, parent, probability, significant_now));
                               contexts.Update(significant);
                               if (significant) {
                                 const bool negative = decoder.DecodeBit(kProbabilityHalf);
                                 state.reconstruction[index] = (negative ? -1.5 : 1.5) * threshold;
                               }
                               return significant;
                             });
    }
    if (check && decoder.bytes_consumed() > present) return u;
  }
  return limit;
}

// EncodeTarp's symbols of one unit (tarp_encoder.cc), found by the decoder's scan: the same
// positions and probabilities, without the work no symbol reads. emit(bit, probability, raw):
// raw bits (signs, refinements) have probability one half.
template <typename Emit>
void ScanUnit(const WaveletLayout &layout, const double *c, const tarp_internal::PassInfo &info,
              PatchDecoder *d, PassScratch *scratch, Emit emit) {
  tarp_internal::CodingState &state = d->state;
  tarp_internal::SignificanceContexts &contexts = *d->contexts;
  const double threshold = std::ldexp(1.0, info.exponent);
  if (info.refinement) {
    double *reconstruction = state.reconstruction.data();
    const double half = 0.5 * threshold;
    for (const uint32_t index : d->refine) {
      const double magnitude = std::fabs(reconstruction[index]);
      const bool up = std::fabs(c[index]) >= magnitude;
      emit(up, kProbabilityHalf, true);
      const double refined = up ? magnitude + half : magnitude - half;
      reconstruction[index] = reconstruction[index] < 0 ? -refined : refined;
    }
    return;
  }
  const uint8_t *significant_now = state.significant.data();
  DecodeSignificancePass(layout, d, scratch,
                         [&](size_t index, size_t band, int32_t parent, double probability) {
                           const bool significant = std::fabs(c[index]) >= threshold;
                           emit(significant,
                                contexts.ProbabilityWithParent(band, parent, probability,
                                                               significant_now),
                                false);
                           contexts.Update(significant);
                           if (significant) {
                             const bool negative = c[index] < 0;
                             emit(negative, kProbabilityHalf, true);
                             state.reconstruction[index] = (negative ? -1.5 : 1.5) * threshold;
                           }
                           return significant;
                         });
}

Status CheckCoefficients(const std::vector<const WaveletLayout *> &layouts,
                         const std::vector<const std::vector<double> *> &coefficients,
                         const std::vector<TarpPlan> &plans, const char *what) {
  HF_RETURN_IF_ERROR(CheckLayouts(layouts, plans, what));
  if (coefficients.size() != plans.size())
    return InvalidArgument(std::string(what) + ": one coefficient array per plan needed");
  for (size_t i = 0; i < plans.size(); ++i) {
    if (coefficients[i] == nullptr || coefficients[i]->size() != Cells(*layouts[i]))
      return InvalidArgument(std::string(what) + ": coefficients do not match the layout");
  }
  return Status::Ok();
}

// Where one pass's symbols lie in the cache's segments.
struct PassSymbols {
  size_t segment = 0;                           // of the cache's
  size_t first_probability = 0, decisions = 0;  // significance decisions
  size_t first_bit = 0, bits = 0;               // first_bit: a word's first
};

// The symbols one call scanned (without a cache, a bit plane's), in memory of their own
// (heap.h): a call's symbols are counted before it scans, so a segment is made at its size and
// never grows (grown, it was copied and stood twice for a moment: 4.6 MB at dragon's peak).
struct SymbolSegment {
  std::vector<uint16_t, PageAllocator<uint16_t>> probabilities;
  std::vector<uint64_t, PageAllocator<uint64_t>> words;
  bool Bit(size_t k) const { return ((words[k / 64] >> (k % 64)) & 1u) != 0; }
};

}  // namespace

// The symbols packed: the probability of each significance decision (clamped, so 16 bits), and
// every bit in coding order (decisions, the sign after each significant one, refinements),
// whose probability is then one half: 2 bytes per decision and a bit per symbol, not 4 bytes
// per symbol (unpacked, dragon's at 2 bpp raised the encoder's peak by 14 MB). Filled on the
// scanning threads in the room the calling thread made for them (a significance pass makes
// exactly one decision per position not yet significant), each pass from a word boundary, so
// that the passes scanned side by side share no word.
struct TarpSymbolCache::Patches {
  std::vector<PatchDecoder> scans;  // each patch's state after the passes scanned
  std::vector<int> scanned;
  std::vector<std::vector<PassSymbols>> passes;  // per patch, per pass scanned
  std::vector<SymbolSegment> segments;
  // What the states were made from.
  std::vector<const WaveletLayout *> layouts;
  std::vector<const double *> coefficients;
  std::vector<int> max_exponents;
};

TarpSymbolCache::TarpSymbolCache() = default;
TarpSymbolCache::~TarpSymbolCache() = default;

StatusOr<std::vector<uint8_t>> EncodeInterleavedTarp(
    const std::vector<const WaveletLayout *> &layouts,
    const std::vector<const std::vector<double> *> &coefficients,
    const std::vector<TarpPlan> &plans, int min_exponent, int threads, TarpSymbolCache *cache) {
  HF_RETURN_IF_ERROR(CheckCoefficients(layouts, coefficients, plans, "EncodeInterleavedTarp"));
  HF_ASSIGN_OR_RETURN(const std::vector<TarpUnit> order, InterleavedTarpOrder(plans, min_exponent));
  TarpSymbolCache local;
  TarpSymbolCache &use = cache != nullptr ? *cache : local;
  const bool keep = cache != nullptr;
  const size_t n = plans.size();
  if (use.patches_ == nullptr || use.patches_->scans.size() != n) {
    use.patches_ = std::make_unique<TarpSymbolCache::Patches>();
    TarpSymbolCache::Patches &fresh = *use.patches_;
    fresh.scans.resize(n);
    fresh.scanned.assign(n, 0);
    fresh.passes.resize(n);
    fresh.layouts.assign(n, nullptr);
    fresh.coefficients.assign(n, nullptr);
    fresh.max_exponents.assign(n, 0);
  }
  TarpSymbolCache::Patches &c = *use.patches_;
  for (size_t i = 0; i < n; ++i) {
    if (c.layouts[i] == layouts[i] && c.coefficients[i] == coefficients[i]->data() &&
        c.max_exponents[i] == plans[i].max_exponent)
      continue;
    c.scans[i] = PatchDecoder();
    c.scanned[i] = 0;
    c.passes[i].clear();  // its symbols stay in the arrays, unread
    c.layouts[i] = layouts[i];
    c.coefficients[i] = coefficients[i]->data();
    c.max_exponents[i] = plans[i].max_exponent;
  }
  auto info_of = [&](const TarpUnit &unit) {
    return tarp_internal::PassAt(unit.pass, plans[unit.patch].max_exponent);
  };
  // The symbols of the passes this call scans, counted from the coefficients (a position is
  // significant from the plane of its magnitude's leading bit): the call's segment is made at
  // their size (without a cache, the largest plane's) before any scan.
  std::vector<std::vector<PassSymbols>> counts(n);  // from pass first_counted[p] on
  const std::vector<int> first_counted = c.scanned;
  {
    std::vector<int> last(n, -1);
    for (const TarpUnit &unit : order)
      if (unit.pass >= c.scanned[unit.patch]) last[unit.patch] = std::max(last[unit.patch], unit.pass);
    std::map<int, std::pair<size_t, size_t>> by_plane;  // decisions and words per exponent
    std::vector<size_t> newly;  // positions significant from plane max_exponent - k
    const double smallest = std::ldexp(1.0, min_exponent);
    for (size_t p = 0; p < n; ++p) {
      if (last[p] < 0) continue;
      const int top = plans[p].max_exponent;
      newly.assign(static_cast<size_t>(top - min_exponent) + 1, 0);
      size_t coded = 0;
      const uint8_t *mask = layouts[p]->coefficient_mask.data();
      const double *values = coefficients[p]->data();
      for (size_t i = 0; i < Cells(*layouts[p]); ++i) {
        if (!mask[i]) continue;
        ++coded;
        const double magnitude = std::fabs(values[i]);
        if (!(magnitude >= smallest)) continue;  // never significant
        int exponent = 0;
        std::frexp(magnitude, &exponent);  // magnitude in [2^(exponent - 1), 2^exponent)
        ++newly[static_cast<size_t>(top - std::min(top, exponent - 1))];
      }
      for (int pass = c.scanned[p]; pass <= last[p]; ++pass) {
        const tarp_internal::PassInfo info = tarp_internal::PassAt(pass, top);
        size_t above = 0;  // significant before this plane's significance pass
        for (int e = top; e > info.exponent; --e) above += newly[static_cast<size_t>(top - e)];
        PassSymbols count;
        if (info.refinement) {
          count.bits = above;
        } else {
          count.decisions = coded - above;
          count.bits = count.decisions + newly[static_cast<size_t>(top - info.exponent)];
        }
        std::pair<size_t, size_t> &plane = by_plane[keep ? 0 : info.exponent];
        plane.first += count.decisions;
        plane.second += (count.bits + 63) / 64;
        counts[p].push_back(count);
      }
    }
    size_t decisions = 0, words = 0;
    for (const auto &[exponent, plane] : by_plane) {
      decisions = std::max(decisions, plane.first);
      words = std::max(words, plane.second);
    }
    if (keep || c.segments.empty()) c.segments.emplace_back();
    c.segments.back().probabilities.reserve(decisions);
    c.segments.back().words.reserve(words);
  }
  // Room for the symbols of a unit about to be scanned (the next pass of its patch: the order
  // keeps a patch's passes in sequence).
  auto make_room = [&](const TarpUnit &unit) {
    const uint32_t p = unit.patch;
    // Set up here, on the calling thread, at most once per patch and call: a small part of
    // the pass it is set up for.
    if (c.scanned[p] == 0) InitDecoder(*layouts[p], plans[p], &c.scans[p], nullptr);
    const PassSymbols &count = counts[p][static_cast<size_t>(unit.pass - first_counted[p])];
    PassSymbols room = count;
    SymbolSegment &segment = c.segments.back();
    room.segment = c.segments.size() - 1;
    room.first_probability = segment.probabilities.size();
    room.first_bit = 64 * segment.words.size();
    segment.probabilities.resize(segment.probabilities.size() + count.decisions);
    segment.words.resize(segment.words.size() + (count.bits + 63) / 64, 0);
    c.passes[p].push_back(room);
  };
  std::atomic<bool> overflow{false};  // a scan made more symbols than counted: a bug
  auto scan = [&](const TarpUnit &unit, PassScratch *scratch) {
    const uint32_t p = unit.patch;
    PassSymbols &symbols = c.passes[p][unit.pass];
    const size_t room = symbols.decisions, bit_room = symbols.bits;
    symbols.decisions = 0;
    symbols.bits = 0;
    SymbolSegment &segment = c.segments[symbols.segment];
    uint16_t *probabilities = segment.probabilities.data() + symbols.first_probability;
    uint64_t *words = segment.words.data() + symbols.first_bit / 64;
    scratch->Fit(layouts[p]->width);
    ScanUnit(*layouts[p], coefficients[p]->data(), info_of(unit), &c.scans[p], scratch,
             [&](bool bit, uint32_t probability, bool raw) {
               if (!raw) {
                 if (symbols.decisions == room) {
                   overflow.store(true, std::memory_order_relaxed);
                   return;
                 }
                 probabilities[symbols.decisions++] =
                     static_cast<uint16_t>(ClampProbability(probability));
               }
               if (symbols.bits == bit_room) {
                 overflow.store(true, std::memory_order_relaxed);
                 return;
               }
               if (bit) words[symbols.bits / 64] |= uint64_t{1} << (symbols.bits % 64);
               ++symbols.bits;
             });
    ++c.scanned[p];
  };
  const bool side_by_side = ResolveThreadCount(threads) > 1;
  PassScratch serial_scratch;
  ArithmeticEncoder encoder;
  std::vector<size_t> to_scan;
  // A bit plane at a time: the units not scanned before (its significance passes, then its
  // refinement passes) are scanned with the patches side by side, and then the plane's units
  // are coded in stream order, the one serial part. Without a cache the plane's symbols are
  // let go after it.
  for (size_t group = 0; group < order.size();) {
    const int exponent = info_of(order[group]).exponent;
    size_t end = group;
    while (end < order.size() && info_of(order[end]).exponent == exponent) ++end;
    size_t significance_end = group;
    while (significance_end < end && !info_of(order[significance_end]).refinement)
      ++significance_end;
    auto scan_units = [&](size_t first, size_t last) {
      to_scan.clear();
      for (size_t k = first; k < last; ++k) {
        if (order[k].pass < c.scanned[order[k].patch]) continue;
        make_room(order[k]);
        to_scan.push_back(k);
      }
      if (!side_by_side) {
        for (size_t k : to_scan) scan(order[k], &serial_scratch);
        return;
      }
      ParallelForLargestFirst(
          to_scan.size(), threads, [&](size_t j) { return Cells(*layouts[order[to_scan[j]].patch]); },
          [&](size_t j) {
            thread_local PassScratch scratch;  // one per thread, as wide as its widest patch
            scan(order[to_scan[j]], &scratch);
          });
    };
    scan_units(group, significance_end);
    scan_units(significance_end, end);
    if (overflow.load()) return InternalError("EncodeInterleavedTarp: more symbols than counted");
    for (size_t u = group; u < end; ++u) {
      const TarpUnit &unit = order[u];
      const PassSymbols &symbols = c.passes[unit.patch][unit.pass];
      const SymbolSegment &segment = c.segments[symbols.segment];
      size_t bit = symbols.first_bit;
      if (info_of(unit).refinement) {
        for (const size_t last = bit + symbols.bits; bit < last; ++bit)
          encoder.EncodeBit(segment.Bit(bit), kProbabilityHalf);
        continue;
      }
      // A decision, and the sign after a significant one.
      const uint16_t *probabilities = segment.probabilities.data() + symbols.first_probability;
      for (size_t k = 0; k < symbols.decisions; ++k) {
        const bool significant = segment.Bit(bit++);
        encoder.EncodeBit(significant, probabilities[k]);
        if (significant) encoder.EncodeBit(segment.Bit(bit++), kProbabilityHalf);
      }
    }
    if (!keep) {
      c.segments.back().probabilities.clear();
      c.segments.back().words.clear();
    }
    group = end;
  }
  return encoder.Finish();
}

void TarpReconstruction(const WaveletLayout &layout, const std::vector<double> &coefficients,
                        const TarpPlan &plan, std::vector<double> *out) {
  const size_t cells = Cells(layout);
  out->assign(cells, 0.0);
  if (plan.passes <= 0 || coefficients.size() != cells) return;
  const int top = plan.max_exponent;
  // Significance pass of plane top - k: pass 2k - 1 (pass 0 for k = 0); its refinement pass:
  // 2k.
  const int lowest_significance = top - plan.passes / 2;
  const int lowest_refinement = top - (plan.passes - 1) / 2;
  const uint8_t *coded = layout.coefficient_mask.data();
  double *r = out->data();
  for (size_t i = 0; i < cells; ++i) {
    if (!coded[i]) continue;
    const double magnitude = std::fabs(coefficients[i]);
    int e = top;
    while (e >= lowest_significance && !(magnitude >= std::ldexp(1.0, e))) --e;
    if (e < lowest_significance) continue;  // not significant within the passes
    const bool negative = coefficients[i] < 0;
    double value = (negative ? -1.5 : 1.5) * std::ldexp(1.0, e);
    for (int plane = e - 1; plane >= lowest_refinement; --plane) {
      const double current = std::fabs(value);
      const double half = 0.5 * std::ldexp(1.0, plane);
      const double refined = magnitude >= current ? current + half : current - half;
      value = value < 0 ? -refined : refined;
    }
    r[i] = value;
  }
}

StatusOr<InterleavedTarpDecoding> DecodeInterleavedTarp(
    const std::vector<const WaveletLayout *> &layouts, const std::vector<TarpPlan> &plans,
    int min_exponent, const uint8_t *data, size_t present, size_t declared,
    uint64_t max_truncated_cell_passes, int threads, std::vector<std::vector<double>> *buffers) {
  HF_RETURN_IF_ERROR(CheckLayouts(layouts, plans, "DecodeInterleavedTarp"));
  if (buffers != nullptr && buffers->size() != plans.size())
    return InvalidArgument("DecodeInterleavedTarp: one buffer per plan needed");
  const size_t size = std::min(present, declared);
  if (size > 0 && data == nullptr) return InvalidArgument("DecodeInterleavedTarp: no data");
  HF_ASSIGN_OR_RETURN(const std::vector<TarpUnit> order, InterleavedTarpOrder(plans, min_exponent));

  InterleavedTarpDecoding out;
  out.units_planned = order.size();
  std::vector<PatchDecoder> decoders = MakeDecoders(layouts, plans, threads, buffers);
  size_t accepted = order.size();
  if (present < declared) {
    accepted = DecodeUnits(layouts, plans, order, order.size(), data, size, true, present,
                           max_truncated_cell_passes, &decoders);
    if (accepted < order.size()) {
      // The first rejected unit changed its patch: decode the accepted prefix again.
      decoders = MakeDecoders(layouts, plans, threads, nullptr);
      DecodeUnits(layouts, plans, order, accepted, data, size, false, 0, 0, &decoders);
    }
  } else {
    DecodeUnits(layouts, plans, order, order.size(), data, size, false, 0, 0, &decoders);
  }
  out.units_decoded = accepted;
  out.passes.assign(plans.size(), 0);
  for (size_t u = 0; u < accepted; ++u) ++out.passes[order[u].patch];
  out.coefficients.resize(plans.size());
  for (size_t i = 0; i < plans.size(); ++i) {
    out.coefficients[i] = std::move(decoders[i].state.reconstruction);
    // Decoded nothing (no passes, or cut before the first): zeros.
    if (out.passes[i] == 0) std::fill(out.coefficients[i].begin(), out.coefficients[i].end(), 0.0);
  }
  return out;
}

}  // namespace hf
