#include "hfcore/patch.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace hf {
namespace {

bool IsFinite(const Vec3 &v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

}  // namespace

Vec3 PatchFrame::PointAt(int i, int j, double h) const {
  const double a = (static_cast<double>(i) + 0.5) * cell_size;
  const double b = (static_cast<double>(j) + 0.5) * cell_size;
  Vec3 p;
  for (int c = 0; c < 3; ++c) p[c] = ((origin[c] + a * u[c]) + b * v[c]) + h * n[c];
  return p;
}

// Rows of [u v n]^-1 are (v x n, n x u, u x v) / det; for an orthonormal right-handed frame
// they are u, v, n themselves.
Vec2 PatchFrame::GridCoordinates(const Vec3 &p) const {
  const Vec3 d = p - origin;
  const Vec3 un = u.cross(v);
  const double det = un.dot(n);
  return Vec2(d.dot(v.cross(n)) / (det * cell_size), d.dot(n.cross(u)) / (det * cell_size));
}

double PatchFrame::HeightOf(const Vec3 &p) const {
  const Vec3 un = u.cross(v);
  return (p - origin).dot(un) / un.dot(n);
}

Status PatchFrame::Validate() const {
  if (!IsFinite(origin) || !IsFinite(u) || !IsFinite(v) || !IsFinite(n) ||
      !std::isfinite(cell_size)) {
    return InvalidArgument("patch frame has non-finite values");
  }
  if (!(cell_size > 0.0)) return InvalidArgument("patch frame cell size must be positive");
  if (width <= 0 || height <= 0) {
    return InvalidArgument("patch grid must be at least 1x1, got " + std::to_string(width) + "x" +
                           std::to_string(height));
  }
  if (cell_count() > kMaxPatchCells) {
    return InvalidArgument("patch grid " + std::to_string(width) + "x" + std::to_string(height) +
                           " exceeds the limit of " + std::to_string(kMaxPatchCells) + " cells");
  }
  for (const Vec3 *axis : {&u, &v, &n}) {
    const double len = axis->norm();
    if (!(len > 0.5 && len < 2.0)) return InvalidArgument("patch frame axis is not unit length");
  }
  // Quantized axes are nearly, not exactly, orthonormal; a volume far from 1 means garbage.
  if (!(std::abs(u.cross(v).dot(n)) > 0.5)) {
    return InvalidArgument("patch frame axes are (nearly) linearly dependent");
  }
  return Status::Ok();
}

size_t Patch::MaskedCount() const {
  size_t count = 0;
  for (uint8_t m : mask) count += m != 0;
  return count;
}

size_t PatchSet::MaskedCount() const {
  size_t count = 0;
  for (const Patch &p : patches) count += p.MaskedCount();
  return count;
}

Status ValidatePatchSet(const PatchSet &set) {
  for (size_t k = 0; k < set.patches.size(); ++k) {
    const Patch &patch = set.patches[k];
    const std::string where = "patch " + std::to_string(k) + ": ";
    const Status frame_status = patch.frame.Validate();
    if (!frame_status.ok()) return InvalidArgument(where + frame_status.message());
    const size_t cells = patch.frame.cell_count();
    if (patch.mask.size() != cells || patch.heights.size() != cells) {
      return InvalidArgument(where + "mask/heights size does not match the " +
                             std::to_string(cells) + "-cell grid");
    }
    for (size_t c = 0; c < cells; ++c) {
      if (patch.mask[c] > 1) return InvalidArgument(where + "mask values must be 0 or 1");
      if (patch.mask[c] && !std::isfinite(patch.heights[c])) {
        return InvalidArgument(where + "non-finite height in cell " + std::to_string(c));
      }
    }
  }
  return Status::Ok();
}

PointList ReconstructPoints(const PatchSet &set, std::vector<uint32_t> *patch_of_point) {
  const size_t count = set.MaskedCount();
  PointList points;
  points.reserve(count);
  if (patch_of_point) {
    patch_of_point->clear();
    patch_of_point->reserve(count);
  }
  for (size_t k = 0; k < set.patches.size(); ++k) {
    const Patch &patch = set.patches[k];
    const PatchFrame &f = patch.frame;
    if (patch.mask.size() != f.cell_count() || patch.heights.size() != f.cell_count()) continue;
    for (int j = 0; j < f.height; ++j) {
      for (int i = 0; i < f.width; ++i) {
        const size_t c = f.CellIndex(i, j);
        if (!patch.mask[c]) continue;
        points.push_back(f.PointAt(i, j, patch.heights[c]));
        if (patch_of_point) patch_of_point->push_back(static_cast<uint32_t>(k));
      }
    }
  }
  return points;
}

std::array<uint8_t, 3> PatchColour(size_t index) {
  // Hue by the golden ratio conjugate: consecutive patches get far-apart hues.
  const double golden = 0.6180339887498949;
  const double hue = std::fmod(0.11 + golden * static_cast<double>(index), 1.0) * 6.0;
  const double value = (index % 2 == 0) ? 0.95 : 0.75;
  const double saturation = (index % 3 == 2) ? 0.55 : 0.85;
  const int sector = static_cast<int>(hue) % 6;
  const double f = hue - std::floor(hue);
  const double p = value * (1.0 - saturation);
  const double q = value * (1.0 - saturation * f);
  const double t = value * (1.0 - saturation * (1.0 - f));
  const double rgb[6][3] = {{value, t, p}, {q, value, p}, {p, value, t},
                            {p, q, value}, {t, p, value}, {value, p, q}};
  auto to_byte = [](double x) {
    return static_cast<uint8_t>(std::lround(std::clamp(x, 0.0, 1.0) * 255.0));
  };
  return {to_byte(rgb[sector][0]), to_byte(rgb[sector][1]), to_byte(rgb[sector][2])};
}

}  // namespace hf
