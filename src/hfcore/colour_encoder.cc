#include "hfcore/colour_encoder.h"

#include <algorithm>
#include <cmath>

#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/layer_colours.h"
#include "hfcore/coding/rate_allocation.h"
#include "hfcore/coding/syntax.h"
#include "hfcore/coding/tarp_interleave.h"
#include "hfcore/parallel.h"

namespace hf {
namespace {

std::vector<PatchRateDistortion> PlaneCurves(const PreparedColours &prepared) {
  std::vector<PatchRateDistortion> curves(prepared.encodings.size());
  for (size_t i = 0; i < curves.size(); ++i)
    for (const TarpTruncationPoint &p : prepared.encodings[i].points)
      curves[i].points.push_back(RatePoint{p.passes ? p.bytes : 0, p.distortion});
  return curves;
}

double LayerDistortion(const PointList &original, const PointList &decoded) {
  double sum = 0;
  for (size_t i = 0; i < original.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double d = original[i][c] - decoded[i][c];
      sum += kColourChannelWeights[c] * d * d;
    }
  return sum;
}

struct LayerCoding {
  int step_exponent = 0;
  std::vector<uint8_t> bytes;
  double distortion = 0;
};

LayerCoding CodeLayer(const PointList &ycbcr, int step_exponent) {
  LayerCoding l;
  l.step_exponent = step_exponent;
  PointList decoded;
  l.bytes = EncodeLayerColours(ycbcr, step_exponent, &decoded);
  l.distortion = LayerDistortion(ycbcr, decoded);
  return l;
}

// The layer's step at the planes' price of a bit: the least 8 * bytes + lambda * distortion;
// the finest without a price (everything fits) and, past `max_bytes`, the finest that fits.
LayerCoding ChooseLayer(const PointList &ycbcr, double lambda, bool finest, double max_bytes) {
  LayerCoding best_fit, smallest;
  bool have_fit = false;
  for (int k = 0; k <= kMaxColourLayerStepExponent; ++k) {
    LayerCoding l = CodeLayer(ycbcr, k);
    const auto cost = [&](const LayerCoding &c) {
      return 8.0 * static_cast<double>(c.bytes.size()) + lambda * c.distortion;
    };
    if (static_cast<double>(l.bytes.size()) <= max_bytes) {
      if (finest) return l;
      if (!have_fit || cost(l) < cost(best_fit)) best_fit = l;
      have_fit = true;
    }
    if (k == 0 || l.bytes.size() < smallest.bytes.size()) smallest = std::move(l);
  }
  return have_fit ? best_fit : smallest;
}

StatusOr<ColourSection> Assemble(const PreparedColours &prepared, const LayerCoding &layer,
                                 const std::vector<size_t> &chosen) {
  const size_t n = prepared.encodings.size();
  ColourHeader header;
  header.min_exponent = static_cast<int8_t>(kColourMinExponent);
  header.planes.resize(n);
  std::vector<TarpPlan> plans(n);
  std::vector<const std::vector<double> *> coefficients(n);
  ColourSection section;
  for (size_t i = 0; i < n; ++i) {
    const TarpEncoding &e = prepared.encodings[i];
    const TarpTruncationPoint &p = e.points[chosen[i]];
    header.planes[i].passes = static_cast<uint32_t>(p.passes);
    header.planes[i].max_exponent =
        static_cast<int8_t>(p.passes ? e.max_exponent : kColourMinExponent);
    plans[i] = {e.max_exponent, p.passes};
    coefficients[i] = &prepared.coefficients[i];
    section.distortion += p.distortion;
  }
  // One stream per channel (syntax.h), each padded to the decoder's cap on cell passes per
  // byte (syntax.h) for its own planes, as the heights are.
  std::vector<uint8_t> streams;
  for (size_t channel = 0; channel < 3; ++channel) {
    std::vector<const WaveletLayout *> channel_layouts;
    std::vector<const std::vector<double> *> channel_coefficients;
    std::vector<TarpPlan> channel_plans;
    for (const size_t k : ColourStreamPlanes(header.version, channel, n / 3)) {
      channel_layouts.push_back(prepared.layouts[k]);
      channel_coefficients.push_back(coefficients[k]);
      channel_plans.push_back(plans[k]);
    }
    HF_ASSIGN_OR_RETURN(std::vector<uint8_t> stream,
                        EncodeInterleavedTarp(channel_layouts, channel_coefficients, channel_plans,
                                              kColourMinExponent));
    const uint64_t min_bytes = MinPositionStreamBytes(
        TarpCellPasses(channel_layouts, channel_plans), prepared.mask_bytes);
    if (stream.size() < min_bytes) stream.resize(min_bytes, 0);
    header.stream_bytes[channel] = static_cast<uint32_t>(stream.size());
    streams.insert(streams.end(), stream.begin(), stream.end());
  }
  const bool has_layer = !prepared.layer_ycbcr.empty();
  header.layer_step_exponent = static_cast<uint8_t>(layer.step_exponent);
  header.layer_bytes = static_cast<uint32_t>(layer.bytes.size());
  BitWriter w;
  WriteColourHeader(header, has_layer, &w);
  section.bytes = w.bytes();
  section.header_bytes = section.bytes.size();
  if (has_layer) {
    section.bytes.insert(section.bytes.end(), layer.bytes.begin(), layer.bytes.end());
    section.layer_bytes = layer.bytes.size();
    section.distortion += layer.distortion;
    section.layer_step_exponent = layer.step_exponent;
  }
  section.bytes.insert(section.bytes.end(), streams.begin(), streams.end());
  section.stream_bytes = streams.size();
  return section;
}

}  // namespace

StatusOr<PreparedColours> PrepareColours(const PatchSet &patches,
                                         const std::vector<WaveletLayout> &layouts,
                                         const PointList &grid_ycbcr,
                                         const PointList &layer_ycbcr, uint64_t mask_bytes,
                                         int threads) {
  const size_t n = patches.patches.size();
  if (layouts.size() != n) return InvalidArgument("colours: one wavelet layout per patch needed");
  std::vector<size_t> first(n + 1, 0);
  for (size_t i = 0; i < n; ++i) first[i + 1] = first[i] + patches.patches[i].MaskedCount();
  if (first[n] != grid_ycbcr.size())
    return InvalidArgument("colours: one colour per patch point needed");
  for (const Vec3 &c : grid_ycbcr)
    if (!c.allFinite()) return InvalidArgument("colours: non-finite colour");
  for (const Vec3 &c : layer_ycbcr)
    if (!c.allFinite()) return InvalidArgument("colours: non-finite colour");
  PreparedColours out;
  out.layouts.resize(3 * n);
  out.coefficients.resize(3 * n);
  out.encodings.resize(3 * n);
  out.layer_ycbcr = layer_ycbcr;
  out.mask_bytes = mask_bytes;
  out.grid_points = grid_ycbcr.size();
  std::vector<Status> status(3 * n);
  ParallelForRange(3 * n, threads, 1, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      const size_t i = k / 3;
      const int channel = static_cast<int>(k % 3);
      const Patch &patch = patches.patches[i];
      const WaveletLayout &layout = layouts[i];
      out.layouts[k] = &layout;
      // The plane, centred on mid-grey so that a patch without passes decodes to grey.
      std::vector<double> &plane = out.coefficients[k];
      plane.assign(patch.mask.size(), 0.0);
      size_t point = first[i];
      for (size_t cell = 0; cell < patch.mask.size(); ++cell)
        if (patch.mask[cell]) plane[cell] = grid_ycbcr[point++][channel] - 128.0;
      status[k] = ForwardWavelet(layout, &plane);
      if (!status[k].ok()) continue;
      auto encoding = EncodeTarp(layout, plane, kColourMinExponent);
      if (!encoding.ok()) {
        status[k] = encoding.status();
        continue;
      }
      out.encodings[k] = std::move(encoding).value();
      for (TarpTruncationPoint &p : out.encodings[k].points)
        p.distortion *= kColourChannelWeights[channel];
    }
  });
  for (const Status &s : status) HF_RETURN_IF_ERROR(s);
  return out;
}

double ColourPlanesDistortion(const PreparedColours &prepared, double bytes) {
  auto a = AllocateForRate(PlaneCurves(prepared), 8.0 * std::max(0.0, bytes));
  return a.ok() ? a.value().total_distortion : 0.0;
}

StatusOr<ColourSection> EncodeColourSection(const PreparedColours &prepared,
                                            const ColourTarget &target) {
  const size_t n = prepared.encodings.size();
  const std::vector<PatchRateDistortion> curves = PlaneCurves(prepared);
  auto chosen_from = [&](const RateAllocation &a) { return a.chosen; };
  const double points =
      static_cast<double>(std::max<size_t>(1, prepared.grid_points + prepared.layer_ycbcr.size()));
  switch (target.kind) {
    case ColourTarget::Kind::kLossless: {
      std::vector<size_t> chosen(n);
      for (size_t i = 0; i < n; ++i) chosen[i] = prepared.encodings[i].points.size() - 1;
      return Assemble(prepared, CodeLayer(prepared.layer_ycbcr, 0), chosen);
    }
    case ColourTarget::Kind::kMeanSquaredError: {
      if (!(target.value >= 0.0)) return InvalidArgument("colour target error must be >= 0");
      HF_ASSIGN_OR_RETURN(RateAllocation a,
                          AllocateForDistortion(curves, target.value * points));
      const LayerCoding layer = ChooseLayer(prepared.layer_ycbcr, a.lambda, a.lambda <= 0, INFINITY);
      HF_ASSIGN_OR_RETURN(ColourSection s, Assemble(prepared, layer, chosen_from(a)));
      s.lambda = a.lambda;
      s.target_met = a.target_met;
      return s;
    }
    case ColourTarget::Kind::kSectionBytes: {
      if (!(target.value >= 0.0)) return InvalidArgument("colour target size must be >= 0");
      // The planes' price at the whole budget sets the layer's step; the planes then get
      // what the layer and the header leave, corrected by the measured size as the
      // positions' allocation does (encoder.cc).
      const double header_guess = 4.0 + 0.25 * static_cast<double>(n);
      HF_ASSIGN_OR_RETURN(RateAllocation first,
                          AllocateForRate(curves, 8.0 * std::max(0.0, target.value - header_guess)));
      bool saturated = true;
      for (size_t i = 0; i < n; ++i)
        saturated = saturated && first.chosen[i] + 1 >= prepared.encodings[i].points.size();
      const LayerCoding layer =
          prepared.layer_ycbcr.empty()
              ? LayerCoding()
              : ChooseLayer(prepared.layer_ycbcr, first.lambda, saturated,
                            0.5 * std::max(0.0, target.value - header_guess));
      double budget = 8.0 * std::max(0.0, target.value - header_guess -
                                              static_cast<double>(layer.bytes.size()));
      ColourSection best_fit, smallest;
      bool have_fit = false, have_smallest = false;
      double fits_budget = -1.0, over_budget = INFINITY;
      for (int attempt = 0; attempt < 8; ++attempt) {
        HF_ASSIGN_OR_RETURN(RateAllocation a, AllocateForRate(curves, budget));
        bool all = true;
        for (size_t i = 0; i < n; ++i)
          all = all && a.chosen[i] + 1 >= prepared.encodings[i].points.size();
        HF_ASSIGN_OR_RETURN(ColourSection s, Assemble(prepared, layer, chosen_from(a)));
        s.lambda = a.lambda;
        const double size = static_cast<double>(s.bytes.size());
        if (size <= target.value) {
          fits_budget = std::max(fits_budget, budget);
          const bool done = target.value - size <= std::max(2.0, 0.002 * target.value) || all;
          if (!have_fit || s.bytes.size() > best_fit.bytes.size()) best_fit = std::move(s);
          have_fit = true;
          if (done) break;
        } else {
          over_budget = std::min(over_budget, budget);
          if (!have_smallest || s.bytes.size() < smallest.bytes.size()) smallest = std::move(s);
          have_smallest = true;
          if (!a.target_met) break;  // even the cheapest points do not fit
        }
        double next = std::max(0.0, budget + 8.0 * (target.value - size));
        if (fits_budget >= 0.0 && over_budget < INFINITY &&
            (next <= fits_budget || next >= over_budget))
          next = 0.5 * (fits_budget + over_budget);
        if (std::abs(next - budget) < 4.0) break;
        budget = next;
      }
      if (have_fit) return best_fit;
      smallest.target_met = false;
      return smallest;
    }
  }
  return InternalError("unknown colour target");
}

}  // namespace hf
