#include "hfcore/coding/syntax.h"

#include <cmath>
#include <cstring>
#include <string>

#include <Eigen/Geometry>

namespace hf {
namespace {

uint32_t FloatBits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

float BitsFloat(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

void WriteSigned(BitWriter *w, int32_t value, int bits) {
  w->WriteBits(static_cast<uint32_t>(value) & ((bits == 32) ? 0xffffffffu : ((1u << bits) - 1)),
               bits);
}

int32_t ReadSigned(BitReader *r, int bits) {
  const uint32_t raw = r->ReadBits(bits);
  const uint32_t sign = 1u << (bits - 1);
  return static_cast<int32_t>(raw ^ sign) - static_cast<int32_t>(sign);
}

int MinPatchHeaderBits(const StreamHeader &s) {
  const int exponent_bits = s.version >= 3 ? 1 : 8;
  int origin_bits = 0;
  for (int a = 0; a < 3; ++a) origin_bits += OriginAxisBits(s, a);
  return origin_bits + 2 + 3 * s.rotation_bits + s.cell_mantissa_bits + exponent_bits + 2 * 6;
}

double QuaternionScale(const StreamHeader &s) {
  return static_cast<double>((1u << (s.rotation_bits - 1)) - 1);
}

}  // namespace

int OriginAxisBits(const StreamHeader &s, int a) {
  if (s.version < kFirstVersionWithOriginRanges) return s.origin_bits;
  return s.origin_axis_bits[a] < s.origin_bits ? s.origin_axis_bits[a] : s.origin_bits;
}

uint32_t OriginBase(const StreamHeader &s, int a) {
  return s.version < kFirstVersionWithOriginRanges ? 0 : s.origin_base[a];
}

void FitOriginRanges(const std::vector<PatchHeader> &headers, StreamHeader *s) {
  if (s->version < kFirstVersionWithOriginRanges) return;
  for (int a = 0; a < 3; ++a) {
    uint32_t lowest = 0, highest = 0;
    for (const PatchHeader &h : headers) {
      if (&h == &headers.front() || h.origin[a] < lowest) lowest = h.origin[a];
      if (&h == &headers.front() || h.origin[a] > highest) highest = h.origin[a];
    }
    int bits = 0;
    while (bits < 31 && (uint64_t{1} << bits) <= uint64_t{highest} - lowest) ++bits;
    s->origin_base[a] = lowest;
    s->origin_axis_bits[a] = static_cast<uint8_t>(bits);
  }
}

void WriteStreamHeader(const StreamHeader &h, BitWriter *w) {
  w->WriteBits(h.version, 8);
  w->WriteBits(static_cast<uint32_t>(h.wavelet), 2);
  w->WriteBits(h.wavelet_levels, 4);
  // Two flag bits, reserved (zero) before version 5; from 5 the first is per_patch_levels.
  w->WriteBits(h.version >= kFirstVersionWithPatchLevels && h.per_patch_levels ? 1 : 0, 2);
  for (float f : h.box_min) w->WriteBits(FloatBits(f), 32);
  WriteSigned(w, h.origin_exponent, 8);
  w->WriteBits(h.origin_bits, 5);
  if (h.version >= kFirstVersionWithOriginRanges) {
    for (int a = 0; a < 3; ++a) {
      w->WriteBits(h.origin_base[a], h.origin_bits);
      w->WriteBits(static_cast<uint32_t>(OriginAxisBits(h, a)), 5);
    }
  }
  w->WriteBits(h.rotation_bits, 5);
  WriteSigned(w, h.height_min_exponent, 8);
  if (h.version >= 3) {
    w->WriteBits(h.cell_mantissa_bits, 4);
    WriteSigned(w, h.cell_exponent_base, 8);
  }
  w->WriteExpGolomb(h.num_patches, 4);
}

Status ParseStreamHeader(BitReader *r, StreamHeader *h) {
  h->version = static_cast<uint8_t>(r->ReadBits(8));
  if (r->ok() && (h->version < kOldestReadableSyntaxVersion ||
                  h->version > kHeightFieldSyntaxVersion)) {
    return Unsupported("height-field stream version " + std::to_string(h->version) +
                       " (this decoder reads versions " +
                       std::to_string(kOldestReadableSyntaxVersion) + " to " +
                       std::to_string(kHeightFieldSyntaxVersion) + ")");
  }
  const uint32_t wavelet = r->ReadBits(2);
  h->wavelet_levels = static_cast<uint8_t>(r->ReadBits(4));
  uint32_t reserved = r->ReadBits(2);
  h->per_patch_levels = false;
  if (h->version >= kFirstVersionWithPatchLevels) {
    h->per_patch_levels = (reserved & 1) != 0;
    reserved &= ~1u;
  }
  for (float &f : h->box_min) f = BitsFloat(r->ReadBits(32));
  h->origin_exponent = static_cast<int8_t>(ReadSigned(r, 8));
  h->origin_bits = static_cast<uint8_t>(r->ReadBits(5));
  bool origin_ranges_ok = true;
  h->origin_base = {0, 0, 0};
  h->origin_axis_bits = {h->origin_bits, h->origin_bits, h->origin_bits};
  if (h->version >= kFirstVersionWithOriginRanges) {
    for (int a = 0; a < 3; ++a) {
      h->origin_base[a] = r->ReadBits(h->origin_bits);
      h->origin_axis_bits[a] = static_cast<uint8_t>(r->ReadBits(5));
      origin_ranges_ok = origin_ranges_ok && h->origin_axis_bits[a] <= h->origin_bits;
    }
  }
  h->rotation_bits = static_cast<uint8_t>(r->ReadBits(5));
  h->height_min_exponent = static_cast<int8_t>(ReadSigned(r, 8));
  h->cell_mantissa_bits = kMaxCellMantissaBits;
  h->cell_exponent_base = 0;
  if (h->version >= 3) {
    h->cell_mantissa_bits = static_cast<uint8_t>(r->ReadBits(4));
    h->cell_exponent_base = static_cast<int8_t>(ReadSigned(r, 8));
  }
  const uint64_t patches = r->ReadExpGolomb(4);
  if (!r->ok()) return CorruptData("height-field stream header is truncated");
  if (wavelet > 1 || reserved != 0) return CorruptData("height-field stream header: bad flags");
  h->wavelet = static_cast<WaveletMode>(wavelet);
  if (h->wavelet_levels > kMaxWaveletLevels)
    return CorruptData("height-field stream header: too many wavelet levels");
  for (float f : h->box_min)
    if (!std::isfinite(f)) return CorruptData("height-field stream header: non-finite box");
  if (h->origin_bits < 1 || h->origin_bits > 31 || h->rotation_bits < 4 || h->rotation_bits > 24)
    return CorruptData("height-field stream header: bad quantization bits");
  if (!origin_ranges_ok)
    return CorruptData("height-field stream header: more origin bits on an axis than in all");
  if (h->cell_mantissa_bits > kMaxCellMantissaBits)
    return CorruptData("height-field stream header: bad cell mantissa bits");
  if (patches > kMaxPatches) return CorruptData("height-field stream header: too many patches");
  // Every patch header needs at least MinPatchHeaderBits(): a tiny file cannot claim many.
  if (patches * MinPatchHeaderBits(*h) > r->bits_left())
    return CorruptData("height-field stream header: more patches than the data can hold");
  h->num_patches = static_cast<uint32_t>(patches);
  return Status::Ok();
}

void WritePointLayerHeader(const PointLayerHeader &h, BitWriter *w) {
  w->WriteExpGolomb(h.count, 0);
  if (h.count == 0) return;
  WriteSigned(w, h.step_exponent, 8);
  for (int32_t o : h.origin) w->WriteSignedExpGolomb(o, 8);
  for (uint8_t b : h.bits) w->WriteBits(b, 5);
  w->WriteExpGolomb(h.stream_bytes, 8);
}

Status ParsePointLayerHeader(BitReader *r, PointLayerHeader *h) {
  *h = PointLayerHeader();
  const uint64_t count = r->ReadExpGolomb(0);
  if (!r->ok()) return CorruptData("point layer header is truncated");
  if (count > kMaxLayerPoints)
    return CorruptData("point layer: " + std::to_string(count) + " points (at most " +
                       std::to_string(kMaxLayerPoints) + ")");
  h->count = static_cast<uint32_t>(count);
  if (count == 0) return Status::Ok();
  h->step_exponent = static_cast<int8_t>(ReadSigned(r, 8));
  for (int32_t &o : h->origin) {
    const int64_t v = r->ReadSignedExpGolomb(8);
    if (r->ok() && (v < INT32_MIN || v > INT32_MAX))
      return CorruptData("point layer header: origin out of range");
    o = static_cast<int32_t>(v);
  }
  int total_bits = 0;
  for (uint8_t &b : h->bits) {
    b = static_cast<uint8_t>(r->ReadBits(5));
    total_bits += b;
  }
  const uint64_t stream_bytes = r->ReadExpGolomb(8);
  if (!r->ok()) return CorruptData("point layer header is truncated");
  for (uint8_t b : h->bits)
    if (b > kMaxLayerAxisBits) return CorruptData("point layer header: bad grid bits");
  // Distinct cells: a grid of 2^total_bits cells holds at most that many points.
  if (total_bits < 27 && count > (uint64_t{1} << total_bits))
    return CorruptData("point layer: " + std::to_string(count) + " points on a grid of " +
                       std::to_string(uint64_t{1} << total_bits) + " cells");
  if (stream_bytes > r->bits_left() / 8)
    return CorruptData("point layer: truncated stream");
  if (count > kMaxLayerPointsPerByte * stream_bytes)
    return CorruptData("point layer: " + std::to_string(count) + " points in " +
                       std::to_string(stream_bytes) + " bytes (at most " +
                       std::to_string(kMaxLayerPointsPerByte) + " per byte)");
  h->stream_bytes = static_cast<uint32_t>(stream_bytes);
  return Status::Ok();
}

void WritePatchHeader(const StreamHeader &s, const PatchHeader &h, BitWriter *w) {
  for (int a = 0; a < 3; ++a) w->WriteBits(h.origin[a] - OriginBase(s, a), OriginAxisBits(s, a));
  w->WriteBits(h.rotation_largest, 2);
  for (int32_t q : h.rotation) WriteSigned(w, q, s.rotation_bits);
  w->WriteBits(h.cell_mantissa, s.cell_mantissa_bits);
  if (s.version >= 3) {
    w->WriteSignedExpGolomb(static_cast<int64_t>(h.cell_exponent) - s.cell_exponent_base, 0);
  } else {
    WriteSigned(w, h.cell_exponent, 8);
  }
  w->WriteExpGolomb(h.width - 1, 5);
  w->WriteExpGolomb(h.height - 1, 5);
  if (s.per_patch_levels) w->WriteExpGolomb(s.wavelet_levels - h.wavelet_levels, 0);
}

Status ParsePatchHeader(const StreamHeader &s, BitReader *r, PatchHeader *h) {
  bool origin_in_range = true;
  for (int a = 0; a < 3; ++a) {
    const uint64_t o = uint64_t{OriginBase(s, a)} + r->ReadBits(OriginAxisBits(s, a));
    origin_in_range = origin_in_range && o < (uint64_t{1} << s.origin_bits);
    h->origin[a] = static_cast<uint32_t>(o);
  }
  h->rotation_largest = static_cast<uint8_t>(r->ReadBits(2));
  for (int32_t &q : h->rotation) q = ReadSigned(r, s.rotation_bits);
  h->cell_mantissa = static_cast<uint16_t>(r->ReadBits(s.cell_mantissa_bits));
  if (s.version >= 3) {
    const int64_t exponent = s.cell_exponent_base + r->ReadSignedExpGolomb(0);
    if (r->ok() && (exponent < -128 || exponent > 127))
      return CorruptData("patch header: cell exponent out of range");
    h->cell_exponent = static_cast<int8_t>(exponent);
  } else {
    h->cell_exponent = static_cast<int8_t>(ReadSigned(r, 8));
  }
  const uint64_t w = r->ReadExpGolomb(5) + 1;
  const uint64_t hgt = r->ReadExpGolomb(5) + 1;
  const uint64_t fewer_levels = s.per_patch_levels ? r->ReadExpGolomb(0) : 0;
  if (!r->ok()) return CorruptData("patch header is truncated");
  if (!origin_in_range) return CorruptData("patch header: origin out of range");
  if (fewer_levels > s.wavelet_levels)
    return CorruptData("patch header: more wavelet levels than the stream allows");
  h->wavelet_levels = static_cast<uint8_t>(s.wavelet_levels - fewer_levels);
  if (w > kMaxGridSide || hgt > kMaxGridSide) return CorruptData("patch header: grid too large");
  const int32_t qmax = static_cast<int32_t>(QuaternionScale(s));
  for (int32_t q : h->rotation)
    if (q < -qmax || q > qmax) return CorruptData("patch header: bad rotation");
  h->width = static_cast<uint32_t>(w);
  h->height = static_cast<uint32_t>(hgt);
  return Status::Ok();
}

void WriteWaveletStreamHeader(const StreamHeader &s, const WaveletStreamHeader &h, BitWriter *w) {
  w->WriteExpGolomb(h.passes, 3);
  if (h.passes == 0) return;
  w->WriteExpGolomb(static_cast<uint64_t>(h.max_exponent - s.height_min_exponent), 3);
}

Status ParseWaveletStreamHeader(const StreamHeader &s, BitReader *r, WaveletStreamHeader *h) {
  const uint64_t passes = r->ReadExpGolomb(3);
  h->passes = 0;
  h->max_exponent = s.height_min_exponent;
  if (!r->ok()) return CorruptData("wavelet stream header is truncated");
  if (passes > kMaxPassesPerPatch) return CorruptData("wavelet stream header: too many passes");
  if (passes == 0) return Status::Ok();
  const uint64_t planes = r->ReadExpGolomb(3);
  if (!r->ok()) return CorruptData("wavelet stream header is truncated");
  if (planes >= kMaxBitplanes || s.height_min_exponent + static_cast<int64_t>(planes) > 127)
    return CorruptData("wavelet stream header: bad bit-plane range");
  // Planes e_max..e_min have 2 * planes + 1 passes.
  if (passes > 2 * planes + 1)
    return CorruptData("wavelet stream header: more passes than its bit planes have");
  h->passes = static_cast<uint32_t>(passes);
  h->max_exponent = static_cast<int8_t>(s.height_min_exponent + static_cast<int64_t>(planes));
  return Status::Ok();
}

void WritePositionHeader(const StreamHeader &s, const PositionHeader &h, BitWriter *w) {
  for (const WaveletStreamHeader &ws : h.patches) WriteWaveletStreamHeader(s, ws, w);
  w->WriteExpGolomb(h.stream_bytes, 10);
}

Status ParsePositionHeader(const StreamHeader &s, uint32_t num_patches, BitReader *r,
                           PositionHeader *h) {
  // Each patch header takes at least one bit.
  if (num_patches > r->bits_left()) return CorruptData("position section header is truncated");
  h->patches.assign(num_patches, WaveletStreamHeader());
  for (WaveletStreamHeader &ws : h->patches) HF_RETURN_IF_ERROR(ParseWaveletStreamHeader(s, r, &ws));
  const uint64_t bytes = r->ReadExpGolomb(10);
  if (!r->ok()) return CorruptData("position section header is truncated");
  if (bytes > 0xffffffffu) return CorruptData("position section header: stream too long");
  h->stream_bytes = static_cast<uint32_t>(bytes);
  return Status::Ok();
}

namespace {

// The plane headers' exponents are coded from the colour section's own finest plane.
StreamHeader ColourPlaneScale(int8_t min_exponent) {
  StreamHeader s;
  s.height_min_exponent = min_exponent;
  return s;
}

}  // namespace

void WriteColourHeader(const ColourHeader &h, bool has_layer, BitWriter *w) {
  w->WriteBits(h.version, 4);
  w->WriteBits(static_cast<uint8_t>(h.min_exponent), 8);
  const StreamHeader scale = ColourPlaneScale(h.min_exponent);
  for (const WaveletStreamHeader &p : h.planes) WriteWaveletStreamHeader(scale, p, w);
  if (has_layer) {
    w->WriteBits(h.layer_step_exponent, 4);
    w->WriteExpGolomb(h.layer_bytes, 10);
  }
  for (const uint32_t bytes : h.stream_bytes) w->WriteExpGolomb(bytes, 10);
}

std::vector<size_t> ColourStreamPlanes(uint8_t version, size_t stream, size_t num_patches) {
  std::vector<size_t> planes;
  if (version == kColourSyntaxVersionOneStream) {
    if (stream == 0)
      for (size_t k = 0; k < 3 * num_patches; ++k) planes.push_back(k);
  } else if (stream < 3) {
    for (size_t i = 0; i < num_patches; ++i) planes.push_back(3 * i + stream);
  }
  return planes;
}

Status ParseColourHeader(uint32_t num_patches, bool has_layer, BitReader *r, ColourHeader *h) {
  h->version = static_cast<uint8_t>(r->ReadBits(4));
  h->min_exponent = static_cast<int8_t>(static_cast<uint8_t>(r->ReadBits(8)));
  if (!r->ok()) return CorruptData("colour section header is truncated");
  if (h->version != kColourSyntaxVersion && h->version != kColourSyntaxVersionOneStream)
    return CorruptData("colour section: unknown version " + std::to_string(h->version));
  if (h->min_exponent < -16 || h->min_exponent > 8)
    return CorruptData("colour section: finest bit plane out of range");
  // Each plane header takes at least one bit.
  const uint64_t planes = 3ull * num_patches;
  if (planes > r->bits_left()) return CorruptData("colour section header is truncated");
  h->planes.assign(planes, WaveletStreamHeader());
  const StreamHeader scale = ColourPlaneScale(h->min_exponent);
  for (WaveletStreamHeader &p : h->planes) {
    const Status s = ParseWaveletStreamHeader(scale, r, &p);
    if (!s.ok()) return CorruptData("colour section: " + s.message());
  }
  h->layer_step_exponent = 0;
  h->layer_bytes = 0;
  if (has_layer) {
    h->layer_step_exponent = static_cast<uint8_t>(r->ReadBits(4));
    const uint64_t bytes = r->ReadExpGolomb(10);
    if (!r->ok()) return CorruptData("colour section header is truncated");
    if (h->layer_step_exponent > kMaxColourLayerStepExponent)
      return CorruptData("colour section: layer step out of range");
    if (bytes > 0xffffffffu) return CorruptData("colour section: layer stream too long");
    h->layer_bytes = static_cast<uint32_t>(bytes);
  }
  h->stream_bytes.assign(h->version == kColourSyntaxVersionOneStream ? 1 : 3, 0);
  for (uint32_t &stream_bytes : h->stream_bytes) {
    const uint64_t bytes = r->ReadExpGolomb(10);
    if (!r->ok()) return CorruptData("colour section header is truncated");
    if (bytes > 0xffffffffu) return CorruptData("colour section: stream too long");
    stream_bytes = static_cast<uint32_t>(bytes);
  }
  return Status::Ok();
}

uint64_t MinMaskBytes(uint64_t total_cells) {
  return (total_cells + kMaxCellsPerMaskByte - 1) / kMaxCellsPerMaskByte;
}

uint64_t MinPositionStreamBytes(uint64_t cell_passes, uint64_t mask_bytes) {
  const uint64_t needed = (cell_passes + kMaxCellPassesPerByte - 1) / kMaxCellPassesPerByte;
  return needed > mask_bytes ? needed - mask_bytes : 0;
}

DecodedFrame DequantizeFrame(const StreamHeader &s, const PatchHeader &h) {
  DecodedFrame f;
  for (int i = 0; i < 3; ++i) {
    f.origin[i] = static_cast<double>(s.box_min[i]) +
                  std::ldexp(static_cast<double>(h.origin[i]), s.origin_exponent);
  }
  // Quaternion (w, x, y, z) from the "smallest three" form.
  const double scale = QuaternionScale(s) * std::sqrt(2.0);
  double q[4];
  double sum = 0.0;
  for (int i = 0, j = 0; i < 4; ++i) {
    if (i == h.rotation_largest) continue;
    q[i] = h.rotation[j++] / scale;
    sum += q[i] * q[i];
  }
  q[h.rotation_largest] = sum < 1.0 ? std::sqrt(1.0 - sum) : 0.0;
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
  if (norm > 0.0) {
    w = q[0] / norm;
    x = q[1] / norm;
    y = q[2] / norm;
    z = q[3] / norm;
  }
  f.axis_u = Vec3(1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y));
  f.axis_v = Vec3(2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x));
  f.normal = Vec3(2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y));
  const int m = s.cell_mantissa_bits;
  f.cell_size = std::ldexp(std::ldexp(1.0, m) + h.cell_mantissa, h.cell_exponent - m);
  f.width = h.width;
  f.height = h.height;
  return f;
}

Status QuantizeFrame(const StreamHeader &s, const Vec3 &origin, const Vec3 &u, const Vec3 &v,
                     const Vec3 &n, double cell_size, uint32_t width, uint32_t height,
                     PatchHeader *out) {
  if (!(cell_size > 0.0) || !std::isfinite(cell_size))
    return InvalidArgument("patch frame: cell size must be positive and finite");
  if (width < 1 || height < 1 || width > kMaxGridSide || height > kMaxGridSide)
    return InvalidArgument("patch frame: grid size out of range");
  const double quantum = std::ldexp(1.0, s.origin_exponent);
  const double limit = std::ldexp(1.0, s.origin_bits) - 1.0;
  for (int i = 0; i < 3; ++i) {
    const double q = std::round((origin[i] - static_cast<double>(s.box_min[i])) / quantum);
    if (!(q >= 0.0 && q <= limit)) return InvalidArgument("patch frame: origin out of range");
    out->origin[i] = static_cast<uint32_t>(q);
  }
  Eigen::Matrix3d rot;
  rot.col(0) = u;
  rot.col(1) = v;
  rot.col(2) = n;
  Eigen::Quaterniond quat(rot);
  quat.normalize();
  const double wxyz[4] = {quat.w(), quat.x(), quat.y(), quat.z()};
  int largest = 0;
  for (int i = 1; i < 4; ++i)
    if (std::abs(wxyz[i]) > std::abs(wxyz[largest])) largest = i;
  const double sign = wxyz[largest] < 0 ? -1.0 : 1.0;
  const double scale = QuaternionScale(s) * std::sqrt(2.0);
  const double qmax = QuaternionScale(s);
  out->rotation_largest = static_cast<uint8_t>(largest);
  for (int i = 0, j = 0; i < 4; ++i) {
    if (i == largest) continue;
    const double q = std::round(sign * wxyz[i] * scale);
    out->rotation[j++] = static_cast<int32_t>(std::max(-qmax, std::min(qmax, q)));
  }
  int exponent = 0;
  const double fraction = std::frexp(cell_size, &exponent);  // cell = fraction * 2^exponent, [0.5,1)
  // cell = (2^m + mant) * 2^(e - m) with 2^m + mant = fraction * 2^(m+1) -> e = exponent - 1.
  const int m = s.cell_mantissa_bits;
  const long one = 1L << m;
  long mantissa = std::lround(fraction * 2.0 * static_cast<double>(one)) - one;
  int e = exponent - 1;
  if (mantissa >= one) {  // rounded up to the next power of two
    mantissa = 0;
    ++e;
  }
  if (e < -128 || e > 127) {
    return InvalidArgument("patch frame: cell size " + std::to_string(cell_size) +
                           " outside the codable range 2^-128..2^127 (coordinate range too "
                           "small or too large)");
  }
  out->cell_mantissa = static_cast<uint16_t>(mantissa);
  out->cell_exponent = static_cast<int8_t>(e);
  out->width = width;
  out->height = height;
  return Status::Ok();
}

}  // namespace hf
