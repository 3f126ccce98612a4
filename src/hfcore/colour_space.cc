#include "hfcore/colour_space.h"

#include <algorithm>
#include <cmath>

namespace hf {

Vec3 Bt709YCbCr(const Vec3 &rgb) {
  const double y = 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
  return Vec3(y, (rgb[2] - y) / 1.8556 + 128.0, (rgb[0] - y) / 1.5748 + 128.0);
}

void Bt709ToRgb8(const Vec3 &ycbcr, uint8_t rgb[3]) {
  const double y = ycbcr[0], cb = ycbcr[1] - 128.0, cr = ycbcr[2] - 128.0;
  const double r = y + 1.5748 * cr;
  const double b = y + 1.8556 * cb;
  const double g = (y - 0.2126 * r - 0.0722 * b) / 0.7152;
  const double v[3] = {r, g, b};
  for (int c = 0; c < 3; ++c) {
    const double x = std::isfinite(v[c]) ? std::round(v[c]) : 0.0;
    rgb[c] = static_cast<uint8_t>(std::clamp(x, 0.0, 255.0));
  }
}

}  // namespace hf
