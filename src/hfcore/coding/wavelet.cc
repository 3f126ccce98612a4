#include "hfcore/coding/wavelet.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "hfcore/coding/grid.h"

namespace hf {
namespace {

// CDF 9/7 lifting factors (Daubechies & Sweldens 1998; JPEG 2000 irreversible transform).
constexpr double kLiftAlpha = -1.586134342059924;
constexpr double kLiftBeta = -0.052980118572961;
constexpr double kLiftGamma = 0.882911075530934;
constexpr double kLiftDelta = 0.443506852043971;
// After the four steps the low band has DC gain K and the high band Nyquist gain 2/K.
constexpr double kLiftK = 1.230174104914001;
constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kLowGain = kSqrt2 / kLiftK;
constexpr double kHighGain = kLiftK / kSqrt2;
// Runs of length 1 (see wavelet.h).
constexpr double kSingleLowGain = kSqrt2;
constexpr double kSingleHighGain = 1.0;

// Whole-sample symmetric extension of a run of `length` >= 2 samples.
inline int Mirror(int i, int length) {
  if (i < 0) return -i;
  if (i >= length) return 2 * (length - 1) - i;
  return i;
}

// One lifting step: samples of class `target` (0 = even/low, 1 = odd/high, by global position
// `start + i`) get factor * (left + right neighbour).
void LiftStep(double *run, int length, int start_parity, int target, double factor) {
  int i = (target ^ start_parity) & 1;
  if (i == 0) {  // left end: mirrored neighbour
    run[0] += factor * (run[1] + run[1]);
    i = 2;
  }
  for (; i + 1 < length; i += 2) run[i] += factor * (run[i - 1] + run[i + 1]);
  if (i == length - 1) run[i] += factor * (run[i - 1] + run[Mirror(i + 1, length)]);
}

void LiftForward(double *run, int length, int parity) {
  LiftStep(run, length, parity, 1, kLiftAlpha);
  LiftStep(run, length, parity, 0, kLiftBeta);
  LiftStep(run, length, parity, 1, kLiftGamma);
  LiftStep(run, length, parity, 0, kLiftDelta);
}

void LiftInverse(double *run, int length, int parity) {
  LiftStep(run, length, parity, 0, -kLiftDelta);
  LiftStep(run, length, parity, 1, -kLiftGamma);
  LiftStep(run, length, parity, 0, -kLiftBeta);
  LiftStep(run, length, parity, 1, -kLiftAlpha);
}

// Lazy-wavelet position of line sample p (line length n) in the Mallat arrangement.
inline int SubbandPosition(int p, int n) { return (p & 1) ? (n + 1) / 2 + p / 2 : p / 2; }

// Calls visit(begin, end) for every maximal run of nonzero mask entries; the whole line when
// mask == nullptr.
template <typename Visit>
void ForEachRun(const uint8_t *mask, int n, Visit visit) {
  if (mask == nullptr) {
    if (n > 0) visit(0, n);
    return;
  }
  int p = 0;
  while (p < n) {
    while (p < n && mask[p] == 0) ++p;
    const int begin = p;
    while (p < n && mask[p] != 0) ++p;
    if (p > begin) visit(begin, p);
  }
}

// 1-D analysis of line `in` (length n) into `out` (Mallat order), run by run.
void ForwardLine(const double *in, const uint8_t *mask, int n, double *out,
                 std::vector<double> *scratch) {
  std::fill(out, out + n, 0.0);
  ForEachRun(mask, n, [&](int begin, int end) {
    const int length = end - begin;
    if (length == 1) {
      const bool odd = begin & 1;
      out[SubbandPosition(begin, n)] = in[begin] * (odd ? kSingleHighGain : kSingleLowGain);
      return;
    }
    double *run = scratch->data();
    std::copy(in + begin, in + end, run);
    LiftForward(run, length, begin & 1);
    for (int i = 0; i < length; ++i) {
      const int p = begin + i;
      out[SubbandPosition(p, n)] = run[i] * ((p & 1) ? kHighGain : kLowGain);
    }
  });
}

// Inverse of ForwardLine; `mask` is the same (pre-transform) line mask.
void InverseLine(const double *in, const uint8_t *mask, int n, double *out,
                 std::vector<double> *scratch) {
  std::fill(out, out + n, 0.0);
  ForEachRun(mask, n, [&](int begin, int end) {
    const int length = end - begin;
    if (length == 1) {
      const bool odd = begin & 1;
      out[begin] = in[SubbandPosition(begin, n)] / (odd ? kSingleHighGain : kSingleLowGain);
      return;
    }
    double *run = scratch->data();
    for (int i = 0; i < length; ++i) {
      const int p = begin + i;
      run[i] = in[SubbandPosition(p, n)] / ((p & 1) ? kHighGain : kLowGain);
    }
    LiftInverse(run, length, begin & 1);
    std::copy(run, run + length, out + begin);
  });
}

// Lazy wavelet of a line mask.
void LazyLine(const uint8_t *in, int n, uint8_t *out) {
  for (int p = 0; p < n; ++p) out[SubbandPosition(p, n)] = in[p];
}

// Zero padding: which coefficients of a full line (length n >= 2) the needed pixels depend on,
// by running the inverse lifting steps backwards on dependency flags.
void NeededLine(const uint8_t *pixels, int n, uint8_t *coefficients, std::vector<uint8_t> *flags) {
  std::vector<uint8_t> &f = *flags;
  std::copy(pixels, pixels + n, f.begin());
  // Inverse order is: even from odd (delta), odd from even (gamma), even from odd (beta), odd
  // from even (alpha). Backwards: each updated sample makes its two neighbours needed.
  const int sources_of_updated[4] = {1, 0, 1, 0};  // class updated by the step, last first
  for (int updated : sources_of_updated) {
    for (int i = updated; i < n; i += 2) {
      if (f[i]) f[Mirror(i - 1, n)] = f[Mirror(i + 1, n)] = 1;
    }
  }
  LazyLine(f.data(), n, coefficients);
}

// Applies `line_op(in, mask_or_null, n, out)` to every row (pass_rows) or column of the region
// width x height of a W-strided grid, in place. `mask` (or null) covers just that region, row
// after row (stride `width`).
template <typename T, typename LineOp>
void ForEachLine(std::vector<T> *grid, int stride, int width, int height, bool rows,
                 const uint8_t *mask, LineOp line_op) {
  const int lines = rows ? height : width;
  const int n = rows ? width : height;
  const size_t step = rows ? 1 : static_cast<size_t>(stride);
  // line_op reads `in` after it has begun writing `out`: `in` is always a copy. A row is
  // contiguous, so its mask is read and its output written in place; a column is gathered
  // and scattered.
  std::vector<T> in(n), out(rows ? 0 : n);
  std::vector<uint8_t> line_mask(mask != nullptr && !rows ? n : 0);
  for (int l = 0; l < lines; ++l) {
    const size_t first = rows ? static_cast<size_t>(l) * stride : static_cast<size_t>(l);
    if (rows) {
      T *line = grid->data() + first;
      std::copy(line, line + n, in.data());
      line_op(in.data(), mask != nullptr ? mask + static_cast<size_t>(l) * width : nullptr, n,
              line);
      continue;
    }
    for (int i = 0; i < n; ++i) in[i] = (*grid)[first + i * step];
    if (mask != nullptr) {
      for (int i = 0; i < n; ++i) line_mask[i] = mask[l + static_cast<size_t>(i) * width];
    }
    line_op(in.data(), mask != nullptr ? line_mask.data() : nullptr, n, out.data());
    for (int i = 0; i < n; ++i) (*grid)[first + i * step] = out[i];
  }
}

Status CheckLayout(const WaveletLayout &layout, const std::vector<double> *values,
                   const char *what) {
  if (values == nullptr) return InvalidArgument(std::string(what) + ": no values");
  HF_RETURN_IF_ERROR(ValidateGrid(layout.width, layout.height, values->size(), what));
  const size_t cells = values->size();
  if (layout.pixel_mask.size() != cells || layout.coefficient_mask.size() != cells ||
      (layout.mode == WaveletMode::kShapeAdaptive &&
       layout.pass_masks.size() != 2 * layout.levels.size())) {
    return InvalidArgument(std::string(what) + ": layout was not made by MakeWaveletLayout");
  }
  for (size_t k = 1; k < layout.pass_masks.size(); ++k) {
    const WaveletLevel &level = layout.levels[k / 2];
    if (layout.pass_masks[k].size() != static_cast<size_t>(level.width) * level.height)
      return InvalidArgument(std::string(what) + ": layout was not made by MakeWaveletLayout");
  }
  return Status::Ok();
}

// The mask the 1-D pass `pass` (2 per level: rows, then columns) of a shape-adaptive layout
// sees, over its level's region (WaveletLayout::pass_masks).
const uint8_t *PassMask(const WaveletLayout &layout, size_t pass) {
  return pass == 0 ? layout.pixel_mask.data() : layout.pass_masks[pass].data();
}

}  // namespace

int EffectiveWaveletLevels(int width, int height, int max_levels) {
  if (width <= 0 || height <= 0) return 0;  // nothing to transform
  int levels = 0;
  while (levels < max_levels && (width >= 2 || height >= 2)) {
    if (width >= 2) width = (width + 1) / 2;
    if (height >= 2) height = (height + 1) / 2;
    ++levels;
  }
  return levels;
}

StatusOr<WaveletLayout> MakeWaveletLayout(const std::vector<uint8_t> &mask, int width, int height,
                                          WaveletMode mode, int max_levels) {
  HF_RETURN_IF_ERROR(ValidateGrid(width, height, mask.size(), "MakeWaveletLayout"));
  if (max_levels < 0 || max_levels > kMaxWaveletLevelCount) {
    return InvalidArgument("MakeWaveletLayout: levels " + std::to_string(max_levels) +
                           " outside 0.." + std::to_string(kMaxWaveletLevelCount));
  }
  if (mode != WaveletMode::kShapeAdaptive && mode != WaveletMode::kZeroPadding) {
    return InvalidArgument("MakeWaveletLayout: unknown wavelet mode " +
                           std::to_string(static_cast<int>(mode)));
  }
  WaveletLayout layout;
  layout.width = width;
  layout.height = height;
  layout.mode = mode;
  const size_t cells = mask.size();
  layout.pixel_mask.resize(cells);
  for (size_t i = 0; i < cells; ++i) layout.pixel_mask[i] = mask[i] != 0;

  // Level regions.
  int w = width, h = height;
  const int level_count = EffectiveWaveletLevels(width, height, max_levels);
  for (int l = 0; l < level_count; ++l) {
    WaveletLevel level{w, h, w >= 2, h >= 2};
    layout.levels.push_back(level);
    if (level.rows) w = (w + 1) / 2;
    if (level.columns) h = (h + 1) / 2;
  }

  // Subbands in coding order and the position -> subband map.
  auto add_band = [&](int level, SubbandOrientation orientation, int x0, int y0, int x1, int y1) {
    if (x1 <= x0 || y1 <= y0) return;
    layout.subbands.push_back({level, orientation, x0, y0, x1 - x0, y1 - y0});
  };
  add_band(level_count, SubbandOrientation::kLL, 0, 0, w, h);
  for (int l = level_count - 1; l >= 0; --l) {
    const WaveletLevel &level = layout.levels[l];
    const int low_w = level.rows ? (level.width + 1) / 2 : level.width;
    const int low_h = level.columns ? (level.height + 1) / 2 : level.height;
    add_band(l + 1, SubbandOrientation::kHL, low_w, 0, level.width, low_h);
    add_band(l + 1, SubbandOrientation::kLH, 0, low_h, low_w, level.height);
    add_band(l + 1, SubbandOrientation::kHH, low_w, low_h, level.width, level.height);
  }
  layout.subband_index.assign(cells, 0);
  for (size_t b = 0; b < layout.subbands.size(); ++b) {
    const Subband &band = layout.subbands[b];
    for (int y = band.y0; y < band.y0 + band.height; ++y) {
      for (int x = band.x0; x < band.x0 + band.width; ++x) {
        layout.subband_index[static_cast<size_t>(y) * width + x] = static_cast<uint8_t>(b);
      }
    }
  }

  // Coefficient mask.
  if (mode == WaveletMode::kShapeAdaptive) {
    // The mask through the passes, on the whole grid; each pass keeps the part it sees (its
    // level's region; the first is the pixel mask itself), the end is the coefficient mask.
    std::vector<uint8_t> work = layout.pixel_mask;
    for (const WaveletLevel &level : layout.levels) {
      for (const bool rows : {true, false}) {
        std::vector<uint8_t> region;
        if (!layout.pass_masks.empty()) {  // not the first pass
          region.resize(static_cast<size_t>(level.width) * level.height);
          for (int y = 0; y < level.height; ++y) {
            std::copy_n(work.begin() + static_cast<size_t>(y) * width, level.width,
                        region.begin() + static_cast<size_t>(y) * level.width);
          }
        }
        layout.pass_masks.push_back(std::move(region));
        if (rows ? level.rows : level.columns) {
          ForEachLine(&work, width, level.width, level.height, rows, nullptr,
                      [](const uint8_t *in, const uint8_t *, int n, uint8_t *out) {
                        LazyLine(in, n, out);
                      });
        }
      }
    }
    layout.coefficient_mask = std::move(work);
  } else {
    layout.coefficient_mask = layout.pixel_mask;
    std::vector<uint8_t> flags(layout.levels.empty() ? 0 : std::max(width, height));
    for (const WaveletLevel &level : layout.levels) {
      for (const bool rows : {true, false}) {
        if (!(rows ? level.rows : level.columns)) continue;
        ForEachLine(&layout.coefficient_mask, width, level.width, level.height, rows, nullptr,
                    [&flags](const uint8_t *in, const uint8_t *, int n, uint8_t *out) {
                      NeededLine(in, n, out, &flags);
                    });
      }
    }
  }
  layout.num_coefficients = static_cast<size_t>(
      std::count(layout.coefficient_mask.begin(), layout.coefficient_mask.end(), 1));
  return layout;
}

Status ForwardWavelet(const WaveletLayout &layout, std::vector<double> *values) {
  HF_RETURN_IF_ERROR(CheckLayout(layout, values, "ForwardWavelet"));
  std::vector<double> &v = *values;
  if (v.empty()) return Status::Ok();
  for (size_t i = 0; i < v.size(); ++i) {
    if (!layout.pixel_mask[i]) v[i] = 0.0;
  }
  const bool adaptive = layout.mode == WaveletMode::kShapeAdaptive;
  std::vector<double> scratch(std::max(layout.width, layout.height));
  auto forward = [&scratch](const double *in, const uint8_t *mask, int n, double *out) {
    ForwardLine(in, mask, n, out, &scratch);
  };
  for (size_t l = 0; l < layout.levels.size(); ++l) {
    const WaveletLevel &level = layout.levels[l];
    if (level.rows) {
      ForEachLine(values, layout.width, level.width, level.height, true,
                  adaptive ? PassMask(layout, 2 * l) : nullptr, forward);
    }
    if (level.columns) {
      ForEachLine(values, layout.width, level.width, level.height, false,
                  adaptive ? PassMask(layout, 2 * l + 1) : nullptr, forward);
    }
  }
  for (size_t i = 0; i < v.size(); ++i) {
    if (!layout.coefficient_mask[i]) v[i] = 0.0;
  }
  return Status::Ok();
}

Status InverseWavelet(const WaveletLayout &layout, std::vector<double> *values) {
  HF_RETURN_IF_ERROR(CheckLayout(layout, values, "InverseWavelet"));
  std::vector<double> &v = *values;
  if (v.empty()) return Status::Ok();
  for (size_t i = 0; i < v.size(); ++i) {
    if (!layout.coefficient_mask[i]) v[i] = 0.0;
  }
  const bool adaptive = layout.mode == WaveletMode::kShapeAdaptive;
  std::vector<double> scratch(std::max(layout.width, layout.height));
  auto inverse = [&scratch](const double *in, const uint8_t *mask, int n, double *out) {
    InverseLine(in, mask, n, out, &scratch);
  };
  for (size_t l = layout.levels.size(); l-- > 0;) {
    const WaveletLevel &level = layout.levels[l];
    if (level.columns) {
      ForEachLine(values, layout.width, level.width, level.height, false,
                  adaptive ? PassMask(layout, 2 * l + 1) : nullptr, inverse);
    }
    if (level.rows) {
      ForEachLine(values, layout.width, level.width, level.height, true,
                  adaptive ? PassMask(layout, 2 * l) : nullptr, inverse);
    }
  }
  for (size_t i = 0; i < v.size(); ++i) {
    if (!layout.pixel_mask[i]) v[i] = 0.0;
  }
  return Status::Ok();
}

}  // namespace hf
