#include "heightfield_flags.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace hftools {

bool ParseDouble(const std::string &text, double *value) {
  if (text.empty()) return false;
  char *end = nullptr;
  errno = 0;
  const double parsed = std::strtod(text.c_str(), &end);
  if (errno != 0 || end == text.c_str() || *end != '\0' || !std::isfinite(parsed)) return false;
  *value = parsed;
  return true;
}

bool ParseInt(const std::string &text, int *value) {
  if (text.empty()) return false;
  char *end = nullptr;
  errno = 0;
  const long parsed = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || end == text.c_str() || *end != '\0') return false;
  if (parsed < -1000000 || parsed > 1000000) return false;
  *value = static_cast<int>(parsed);
  return true;
}

namespace {

std::string RateGiven(HeightFieldFlagTarget t) {
  if (*t.rate_given) return "give only one of -bpp, -bytes, -psnr, -all_bitplanes";
  *t.rate_given = true;
  return "";
}

std::string SetAngle(const std::string &v, double *angle) {
  double a = 0;
  if (!ParseDouble(v, &a) || !(a > 0 && a < 90)) return "expects an angle in (0, 90) degrees";
  *angle = a;
  return "";
}

// An integer flag in [lo, hi] stored through `set`.
std::function<std::string(const std::string &, HeightFieldFlagTarget)> IntFlag(
    int lo, int hi, std::function<void(int, hfdraco::HeightFieldEncoderOptions *)> set) {
  return [lo, hi, set](const std::string &v, HeightFieldFlagTarget t) -> std::string {
    int n = 0;
    if (!ParseInt(v, &n) || n < lo || n > hi)
      return "expects an integer in " + std::to_string(lo) + ".." + std::to_string(hi);
    set(n, t.options);
    return "";
  };
}

}  // namespace

const std::vector<HeightFieldFlag> &HeightFieldFlags() {
  static const std::vector<HeightFieldFlag> *const flags = new std::vector<HeightFieldFlag>{
      {"-bpp", "<bits>", "target size in bits per input point, whole stream, default=2.",
       [](const std::string &v, HeightFieldFlagTarget t) {
         double bpp = 0;
         if (!ParseDouble(v, &bpp) || !(bpp > 0 && bpp <= 1000))
           return std::string("expects a rate in (0, 1000]");
         t.options->bits_per_point = bpp;
         return RateGiven(t);
       }},
      {"-bytes", "<n>", "target size in bytes (instead of -bpp).",
       [](const std::string &v, HeightFieldFlagTarget t) {
         double bytes = 0;
         if (!ParseDouble(v, &bytes) || !(bytes >= 1 && bytes <= 9e15) ||
             bytes != std::floor(bytes))
           return std::string("expects a positive whole number of bytes");
         t.options->target_bytes = static_cast<int64_t>(bytes);
         return RateGiven(t);
       }},
      {"-psnr", "<dB>",
       "target quality instead of a size: PSNR of the paper's E_rms,\n"
       "                        20 log10(bbox diagonal / E_rms), measured while encoding.",
       [](const std::string &v, HeightFieldFlagTarget t) {
         double psnr = 0;
         if (!ParseDouble(v, &psnr) || !(psnr > 0 && psnr < 300))
           return std::string("expects dB in (0, 300)");
         t.options->target_psnr = psnr;
         return RateGiven(t);
       }},
      {"-all_bitplanes", nullptr, "code every bit plane (finest quality, largest size).",
       [](const std::string &, HeightFieldFlagTarget t) {
         t.options->all_bitplanes = true;
         return RateGiven(t);
       }},
      {"-split_angle", "<deg>", "normal-cone half angle of the partition's split (c0).",
       [](const std::string &v, HeightFieldFlagTarget t) {
         return SetAngle(v, &t.options->split_angle_degrees);
       }},
      {"-merge_angle", "<deg>", "relaxed cone half angle of the merge (c1 < c0).",
       [](const std::string &v, HeightFieldFlagTarget t) {
         return SetAngle(v, &t.options->merge_angle_degrees);
       }},
      {"-max_patches", "<n>", "cap on the number of patches.",
       IntFlag(1, 1000000,
               [](int n, hfdraco::HeightFieldEncoderOptions *o) { o->max_patches = n; })},
      {"-scale", "<s>",
       "resampled points per input point (up/down-sampling), or auto\n"
       "                        (default): the best of a half-octave ladder measured\n"
       "                        for the target; below 3 bits per point searched from\n"
       "                        bpp/4 down to 0.006 (fewer decoded points, coarser\n"
       "                        frames), from 3 among 1, 1.5, 2, 3, 4, 6 up to 0.75 x\n"
       "                        the bits per point.",
       [](const std::string &v, HeightFieldFlagTarget t) {
         if (v == "auto") {
           t.options->sampling_scale = 0;
           return std::string();
         }
         double s = 0;
         if (!ParseDouble(v, &s) || !(s >= 0.005 && s <= 16))
           return std::string("expects a value in [0.005, 16] or auto");
         t.options->sampling_scale = s;
         return std::string();
       }},
      {"-quality_metric", "<m>",
       "points (default) | mls: what -psnr targets and the resampling\n"
       "                        optimises. points: the decoded points themselves (e_mesh_sym\n"
       "                        against the input's faces if it has any, which the heights\n"
       "                        are then put on; else against its MLS surface). mls: the\n"
       "                        paper's E_rms between MLS surfaces (docs/metrics.md).",
       [](const std::string &v, HeightFieldFlagTarget t) {
         using Metric = hfdraco::HeightFieldEncoderOptions::QualityMetric;
         if (v == "points") {
           t.options->quality_metric = Metric::kPoints;
         } else if (v == "mls") {
           t.options->quality_metric = Metric::kMls;
         } else {
           return std::string("expects points or mls");
         }
         return std::string();
       }},
      {"-trim_borders", "<b>",
       "auto (default) | on | off: leave out support cells beyond the\n"
       "                        input's open borders (holes, scan edges); auto = on for\n"
       "                        point clouds and meshes with open borders, off for closed.",
       [](const std::string &v, HeightFieldFlagTarget t) {
         if (v == "auto") t.options->trim_borders = -1;
         else if (v == "on") t.options->trim_borders = 1;
         else if (v == "off") t.options->trim_borders = 0;
         else return std::string("expects auto, on or off");
         return std::string();
       }},
      {"-precompensate", "<n>",
       "iterations of the height correction against the MLS smoothing\n"
       "                        of the decoded points (0 = off), default=1 with\n"
       "                        -quality_metric mls or a mesh input, 0 for a point\n"
       "                        cloud with -quality_metric points.",
       IntFlag(0, 8,
               [](int n, hfdraco::HeightFieldEncoderOptions *o) {
                 o->precompensation_iterations = n;
               })},
      {"-zero_padding", nullptr, "the paper's zero-padded DWT instead of the shape-adaptive one.",
       [](const std::string &, HeightFieldFlagTarget t) {
         t.options->zero_padding = true;
         return std::string();
       }},
      {"-levels", "<n>", "most wavelet decomposition levels, default=4 (a patch\n                        takes fewer where that codes better at the rate).",
       IntFlag(0, 8,
               [](int n, hfdraco::HeightFieldEncoderOptions *o) { o->wavelet_levels = n; })},
      {"-color_codec", "<c>",
       "heightfield (default) | draco: colours coded on the patch grids\n"
       "                        (wavelet and tarp like the heights, sharing -bpp with the\n"
       "                        geometry), or carried from the nearest input point by\n"
       "                        Draco's attribute coder (docs/colour.md).",
       [](const std::string &v, HeightFieldFlagTarget t) {
         using Codec = hfdraco::HeightFieldEncoderOptions::ColourCodec;
         if (v == "heightfield") t.options->colour_codec = Codec::kHeightField;
         else if (v == "draco") t.options->colour_codec = Codec::kDraco;
         else return std::string("expects heightfield or draco");
         return std::string();
       }},
      {"-color_weight", "<w>",
       "weight of colour against geometry in the split of the bits,\n"
       "                        default=1: the split maximises geometry PSNR + w x\n"
       "                        colour PSNR ((6 Y + Cb + Cr) / 8 weighted).",
       [](const std::string &v, HeightFieldFlagTarget t) {
         double w = 0;
         if (!ParseDouble(v, &w) || !(w >= 0 && w <= 1000))
           return std::string("expects a weight in [0, 1000]");
         t.options->colour_weight = w;
         return std::string();
       }},
      {"-color_bpp", "<bits>",
       "pins the colour section's share of -bpp (bits per input point)\n"
       "                        instead of the weighted split.",
       [](const std::string &v, HeightFieldFlagTarget t) {
         double b = 0;
         if (!ParseDouble(v, &b) || !(b > 0 && b <= 1000))
           return std::string("expects bits per point in (0, 1000]");
         t.options->colour_bits_per_point = b;
         return std::string();
       }},
      {"-normals", "<m>",
       "coded (default) | derived: the input's normals carried by Draco's\n"
       "                        coder (-qn), or normals the decoder derives from the decoded\n"
       "                        height fields at zero bits (with or without input normals).",
       [](const std::string &v, HeightFieldFlagTarget t) {
         using Mode = hfdraco::HeightFieldEncoderOptions::NormalsMode;
         if (v == "coded") t.options->normals = Mode::kCoded;
         else if (v == "derived") t.options->normals = Mode::kDerived;
         else return std::string("expects coded or derived");
         return std::string();
       }},
      {"-report_errors", "<r>",
       "all (default) | needed: measure every error figure of the\n"
       "                        report, or only those the encode needs (the others, such\n"
       "                        as E_rms and the border split, are then not printed;\n"
       "                        the same file, up to 10 % faster on dragon at 2 bpp).",
       [](const std::string &v, HeightFieldFlagTarget t) {
         if (v == "all") t.options->measure_all_errors = true;
         else if (v == "needed") t.options->measure_all_errors = false;
         else return std::string("expects all or needed");
         return std::string();
       }},
      {"-threads", "<n>", "worker threads, default=all cores (same output for any count).",
       IntFlag(1, 1024, [](int n, hfdraco::HeightFieldEncoderOptions *o) { o->threads = n; })},
  };
  return *flags;
}

}  // namespace hftools
