// hfdraco_bench: runs a list of codec configurations on one model inside one process and
// reports size, geometry error, time and memory for each, as a table, CSV and an SVG plot.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "bench_report.h"
#include "bench_scaling.h"
#include "bumpy_sphere.h"
#include "draco/core/decoder_buffer.h"
#include "draco/core/encoder_buffer.h"
#include "draco_ext/decode.h"
#include "draco_ext/geometry_io.h"
#include "draco_ext/point_conversion.h"
#include "draco_ext/stock_encode.h"
#include "hfcore/colour_metrics.h"
#include "hfcore/heap.h"
#include "hfcore/metrics.h"
#include "hfdraco/hfdraco.h"
#include "progress_line.h"

namespace {

struct CodecConfig {
  std::string codec;
  std::string params;
  // Encodes the input into `out`; may add codec-specific breakdown entries to `extra`.
  std::function<draco::Status(const draco::PointCloud &, draco::EncoderBuffer *,
                              std::vector<std::pair<std::string, std::string>> *)>
      encode;
  // The height field's encode of a cloud handed over, as hfdraco_encoder does (the encoder
  // frees its positions once read): the memory pass's children use it. Empty for the others.
  std::function<draco::Status(std::unique_ptr<draco::PointCloud>, draco::EncoderBuffer *)>
      encode_handed_over;
};

struct Options {
  std::string input;
  std::string csv_path;
  std::string svg_path;
  int runs = 3;
  int threads = 0;
  int qp_min = 8, qp_max = 16;
  int compression_level = 7;
  // The height field's effort levels (its -cl: how much of the grid search and the trials
  // run), a row each.
  std::vector<int> hf_levels = {7};
  bool kd_tree = true, sequential = true, heightfield = true;
  std::vector<double> bpps = {1.0, 1.5, 2.0, 3.0, 4.0};
  bool measure_memory = true;
  bool quiet = false;
  // Colours: generated ones painted on the input (-paint_colors), GENERIC attributes dropped
  // (-skip_generic: a LAS file's intensity, returns...), and the height field's colour codecs.
  bool paint_colours = false;
  bool skip_generic = false;
  // The height field's colour coders, a row each; kNone: the colours dropped (the
  // geometry-only file, for the cost of colour in size and decode time).
  enum class ColourRow { kGrid, kDraco, kNone };
  std::vector<ColourRow> colour_codecs = {ColourRow::kGrid};
  std::vector<hfdraco::HeightFieldEncoderOptions::NormalsMode> normals_modes = {
      hfdraco::HeightFieldEncoderOptions::NormalsMode::kCoded};
  bool bpp_given = false;
  std::vector<double> scaling;  // -scaling: surface sizes in millions of points
  double scaling_scale = 0.0;   // -scale: fixed grid density for -scaling
};

// The items of a comma-separated list ("a,b,c"; an empty string gives one empty item).
std::vector<std::string> SplitList(const std::string &list) {
  std::vector<std::string> items;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    items.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  return items;
}

void Usage() {
  std::printf(
      "Usage: hfdraco_bench -i MODEL [options]\n"
      "       hfdraco_bench -scaling LIST|default [-bpp X] [-scale S] [-threads N] [-cl N]\n"
      "                     [-hf_cl N] [-csv FILE] [-svg FILE] [-no_memory]\n"
      "Runs codec configurations on MODEL (PLY/OBJ/LAS/DRC, read as a point cloud) in one process\n"
      "and prints one row per configuration: size, bits per input point, paper E_rms (units of\n"
      "1e-4 x bbox diagonal) and its PSNR, the exact mesh error e_mesh_sym (same units; only\n"
      "when MODEL has faces), MPEG D1/D2 PSNR, point counts, median encode/decode times and\n"
      "peak memory.\n\n"
      "  -i FILE        input model (required)\n"
      "  -runs N        timed repetitions per configuration, median reported (default 3)\n"
      "  -qp A:B        kd-tree position quantization sweep (default 8:16)\n"
      "  -cl N          Draco compression level for the stock codecs (default 7)\n"
      "  -hf_cl LIST    the height field's compression levels, a row each (default 7): from\n"
      "                 7 the whole grid search and the trials, 4-6 no runner-up trials,\n"
      "                 1-3 no trials, 0 no search (README, effort)\n"
      "  -codecs LIST   comma-separated subset of kd_tree,sequential,heightfield (default: all)\n"
      "  -bpp LIST      height-field rates in bits per input point (default 1,1.5,2,3,4)\n"
      "  -csv FILE      also write the rows as CSV\n"
      "  -svg FILE      also write a rate-distortion plot (bpp against PSNR)\n"
      "  -threads N     threads for the metrics (default: all cores)\n"
      "  -no_memory     do not measure peak memory (it re-runs each codec in a child process\n"
      "                 holding the input point cloud; a height-field child reads MODEL's faces\n"
      "                 and prepares them, and hands the cloud over, in one heap arena, as\n"
      "                 hfdraco_encoder does; the timed pass runs with the default arenas)\n"
      "  -paint_colors  replace the input's colours by generated ones (a gradient on one half,\n"
      "                 a checkerboard on the other: hfdraco_make_surface -colors)\n"
      "  -skip_generic  drop the input's GENERIC attributes (a LAS file's intensity, returns...)\n"
      "  -normals LIST  coded,derived: the height field's normals (input's by Draco, or\n"
      "                 derived from the decoded heights at zero bits), a row each; D2 uses them\n"
      "  -color_codecs LIST  heightfield,draco,none: the height field's colour coders, a row\n"
      "                 each (default heightfield; docs/colour.md); none drops the colours\n"
      "                 (the geometry-only file at the same rate, e.g. for decode times)\n"
      "  -quiet         no progress on stderr (else a line per configuration as it finishes,\n"
      "                 for the memory pass and the timed pass, and the progress of encodes\n"
      "                 that take over 1 s: one updating line on a terminal, a line per\n"
      "                 10%% or 10 s in a log)\n"
      "\n"
      "  -scaling LIST  cost per point instead of a model: generates the bumpy sphere of\n"
      "                 hfdraco_make_surface at each size of LIST (millions of points, e.g.\n"
      "                 0.05,0.1,0.25; 'default' = 0.25,1,4,8), encodes it with the height\n"
      "                 field at one -bpp rate (default 2; -threads: its encoder threads;\n"
      "                 -hf_cl: one level) and\n"
      "                 with kd_tree qp=11 (-cl) for reference, decodes both, one timed run\n"
      "                 each. Rows: bytes, bpp, encode seconds (wall and CPU), decode\n"
      "                 seconds, encode and decode peak memory (MiB and bytes per input\n"
      "                 point; the input counts in the encoder's), encode us per point and\n"
      "                 its ratio to the smallest size's. -svg: log-log plot of time and\n"
      "                 peak memory per point against points.\n"
      "  -scale S       with -scaling: a fixed grid density (resampled points per input\n"
      "                 point) instead of the one the rate chooses, so that every size\n"
      "                 does the same work per point\n");
}

bool ParseInt(const char *s, int *out) {
  char *end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || v < -1000000 || v > 1000000) return false;
  *out = static_cast<int>(v);
  return true;
}

int ParseArgs(int argc, char **argv, Options *o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    auto need_value = [&]() {
      if (!has_value) std::fprintf(stderr, "Error: %s needs a value.\n", a.c_str());
      return has_value;
    };
    if (a == "-h" || a == "-?" || a == "--help") {
      Usage();
      return 0;
    } else if (a == "-i") {
      if (!need_value()) return 1;
      o->input = argv[++i];
    } else if (a == "-runs") {
      if (!need_value() || !ParseInt(argv[++i], &o->runs) || o->runs < 1) {
        std::fprintf(stderr, "Error: -runs needs a positive integer.\n");
        return 1;
      }
    } else if (a == "-threads") {
      if (!need_value() || !ParseInt(argv[++i], &o->threads) || o->threads < 0) {
        std::fprintf(stderr, "Error: -threads needs a non-negative integer.\n");
        return 1;
      }
    } else if (a == "-cl") {
      if (!need_value() || !ParseInt(argv[++i], &o->compression_level) ||
          o->compression_level < 0 || o->compression_level > 10) {
        std::fprintf(stderr, "Error: -cl needs an integer in 0..10.\n");
        return 1;
      }
    } else if (a == "-hf_cl") {
      if (!need_value()) return 1;
      o->hf_levels.clear();
      for (const std::string &item : SplitList(argv[++i])) {
        int level = -1;
        if (!ParseInt(item.c_str(), &level) || level < 0 || level > 10) {
          std::fprintf(stderr, "Error: bad level '%s' in -hf_cl (0..10).\n", item.c_str());
          return 1;
        }
        o->hf_levels.push_back(level);
      }
      if (o->hf_levels.empty()) {
        std::fprintf(stderr, "Error: -hf_cl needs a level.\n");
        return 1;
      }
    } else if (a == "-qp") {
      if (!need_value()) return 1;
      const std::string v = argv[++i];
      const size_t colon = v.find(':');
      const std::string lo = v.substr(0, colon), hi = colon == std::string::npos ? lo : v.substr(colon + 1);
      if (!ParseInt(lo.c_str(), &o->qp_min) || !ParseInt(hi.c_str(), &o->qp_max) ||
          o->qp_min < 1 || o->qp_max > 30 || o->qp_min > o->qp_max) {
        std::fprintf(stderr, "Error: -qp needs A:B with 1 <= A <= B <= 30.\n");
        return 1;
      }
    } else if (a == "-codecs") {
      if (!need_value()) return 1;
      o->kd_tree = o->sequential = o->heightfield = false;
      for (const std::string &name : SplitList(argv[++i])) {
        if (name == "kd_tree") {
          o->kd_tree = true;
        } else if (name == "sequential") {
          o->sequential = true;
        } else if (name == "heightfield") {
          o->heightfield = true;
        } else {
          std::fprintf(stderr, "Error: unknown codec '%s' in -codecs.\n", name.c_str());
          return 1;
        }
      }
    } else if (a == "-bpp") {
      if (!need_value()) return 1;
      o->bpp_given = true;
      o->bpps.clear();
      for (const std::string &item : SplitList(argv[++i])) {
        char *end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        if (item.empty() || *end != '\0' || !(v > 0 && v < 1000)) {
          std::fprintf(stderr, "Error: bad rate '%s' in -bpp.\n", item.c_str());
          return 1;
        }
        o->bpps.push_back(v);
      }
    } else if (a == "-csv") {
      if (!need_value()) return 1;
      o->csv_path = argv[++i];
    } else if (a == "-svg") {
      if (!need_value()) return 1;
      o->svg_path = argv[++i];
    } else if (a == "-no_memory") {
      o->measure_memory = false;
    } else if (a == "-paint_colors") {
      o->paint_colours = true;
    } else if (a == "-skip_generic") {
      o->skip_generic = true;
    } else if (a == "-normals") {
      if (!need_value()) return 1;
      o->normals_modes.clear();
      for (const std::string &name : SplitList(argv[++i])) {
        if (name == "coded") {
          o->normals_modes.push_back(hfdraco::HeightFieldEncoderOptions::NormalsMode::kCoded);
        } else if (name == "derived") {
          o->normals_modes.push_back(hfdraco::HeightFieldEncoderOptions::NormalsMode::kDerived);
        } else {
          std::fprintf(stderr, "Error: unknown normals mode '%s' in -normals.\n", name.c_str());
          return 1;
        }
      }
    } else if (a == "-color_codecs") {
      if (!need_value()) return 1;
      o->colour_codecs.clear();
      for (const std::string &name : SplitList(argv[++i])) {
        if (name == "heightfield") {
          o->colour_codecs.push_back(Options::ColourRow::kGrid);
        } else if (name == "draco") {
          o->colour_codecs.push_back(Options::ColourRow::kDraco);
        } else if (name == "none") {
          o->colour_codecs.push_back(Options::ColourRow::kNone);
        } else {
          std::fprintf(stderr, "Error: unknown colour codec '%s' in -color_codecs.\n", name.c_str());
          return 1;
        }
      }
    } else if (a == "-quiet") {
      o->quiet = true;
    } else if (a == "-scale") {
      if (!need_value()) return 1;
      char *end = nullptr;
      const double v = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(v > 0 && v <= 16)) {
        std::fprintf(stderr, "Error: -scale takes a grid density in (0, 16], got '%s'.\n",
                     argv[i]);
        return 1;
      }
      o->scaling_scale = v;
    } else if (a == "-scaling") {
      if (!need_value()) return 1;
      const std::string error = hfbench::ParseScalingSizes(argv[++i], &o->scaling);
      if (!error.empty()) {
        std::fprintf(stderr, "Error: %s\n", error.c_str());
        return 1;
      }
    } else {
      std::fprintf(stderr, "Error: unknown option '%s' (see -h).\n", a.c_str());
      return 1;
    }
  }
  if (!o->scaling.empty()) {
    if (!o->input.empty()) {
      std::fprintf(stderr, "Error: -scaling generates its surfaces; it takes no -i.\n");
      return 1;
    }
    if (o->bpp_given && o->bpps.size() != 1) {
      std::fprintf(stderr, "Error: -scaling takes one -bpp rate.\n");
      return 1;
    }
    if (o->hf_levels.size() != 1) {
      std::fprintf(stderr, "Error: -scaling takes one -hf_cl level.\n");
      return 1;
    }
    return -1;
  }
  if (o->scaling_scale > 0) {
    std::fprintf(stderr, "Error: -scale only applies to -scaling.\n");
    return 1;
  }
  if (o->input.empty()) {
    std::fprintf(stderr, "Error: no input model (-i).\n");
    return 1;
  }
  return -1;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

double NowMs() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count();
}

// The input's faces, the surface the height-field method's points metric resamples on (as
// hfdraco_encoder does for a mesh file), read by the configurations when they run: the timed
// pass gives the mesh (each encode prepares it, as its time should include), a memory child
// the surface it prepared itself from the file and then freed the mesh (as hfdraco_encoder).
struct HeightFieldReference {
  const draco::Mesh *mesh = nullptr;
  std::shared_ptr<const hfdraco::ReferenceSurface> surface;
};

// The faces of `path` as a reference surface; null without faces (or unreadable).
std::shared_ptr<const hfdraco::ReferenceSurface> PrepareReference(const std::string &path,
                                                                   int threads) {
  auto read = hfdraco::ReadGeometryFile(path);
  if (!read.ok()) return nullptr;
  const draco::Mesh *mesh = hfdraco::AsMesh(read.value().get());
  if (mesh == nullptr || mesh->num_faces() == 0) return nullptr;
  auto surface = hfdraco::MakeReferenceSurface(*mesh, threads);
  return surface.ok() ? surface.value() : nullptr;
}

// Peak resident set of one encode + decode, measured in a child process so that each
// configuration gets its own figure. Includes the input point cloud the parent had loaded
// (as a tool holds it); a height-field child prepares the input's faces itself (`reference`,
// from `path`; the parent holds no mesh then) and hands the cloud over to the encoder (its
// copy of `pc`: the parent's stays).
double MeasurePeakMib(const CodecConfig &config, std::unique_ptr<draco::PointCloud> *pc,
                      const std::string &path, int threads, HeightFieldReference *reference) {
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    if (config.codec == "heightfield") {
      // As hfdraco_encoder does: one heap arena (the parent has started no threads yet, so
      // there is only the main one), the faces prepared and what that freed released.
      hf::UseOneHeapArena();
      reference->surface = PrepareReference(path, threads);
      hf::ReleaseFreeHeap();
    }
    draco::EncoderBuffer buffer;
    std::vector<std::pair<std::string, std::string>> extra;
    const draco::Status encoded = config.encode_handed_over
                                      ? config.encode_handed_over(std::move(*pc), &buffer)
                                      : config.encode(**pc, &buffer, &extra);
    if (!encoded.ok()) _exit(1);
    draco::DecoderBuffer in;
    in.Init(buffer.data(), buffer.size());
    _exit(hfdraco::DecodeGeometry(&in).ok() ? 0 : 1);
  }
  int status = 0;
  struct rusage usage;
  if (wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return -1;
  return usage.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
}

// Height-field encodes take the input's faces from `*reference` when they run (either member
// may be null) and report to `*progress` when it is set (main sets both per pass).
using EncodeProgressFn = std::function<void(const hfdraco::EncodeProgress &)>;
std::vector<CodecConfig> BuildConfigs(const Options &o, const HeightFieldReference *reference,
                                      const EncodeProgressFn *progress, bool with_colour) {
  std::vector<CodecConfig> configs;
  auto stock = [&](hfdraco::StockMethod method, int qp) {
    hfdraco::StockEncodeOptions so;
    so.method = method;
    so.position_quantization_bits = qp;
    so.compression_level = o.compression_level;
    so.encode_as_point_cloud = true;
    return [so](const draco::PointCloud &pc, draco::EncoderBuffer *out,
                std::vector<std::pair<std::string, std::string>> *) {
      // StockEncode may delete skipped attributes: work on a copy.
      draco::PointCloud copy;
      copy.Copy(pc);
      return hfdraco::StockEncode(so, &copy, out);
    };
  };
  const std::string cl = " cl=" + std::to_string(o.compression_level);
  if (o.kd_tree) {
    for (int qp = o.qp_min; qp <= o.qp_max; ++qp)
      configs.push_back({"kd_tree", "qp=" + std::to_string(qp) + cl,
                         stock(hfdraco::StockMethod::kKdTree, qp), nullptr});
  }
  if (o.sequential) {
    for (int qp : {11, 14}) {
      if (qp < o.qp_min || qp > o.qp_max) continue;
      configs.push_back({"sequential", "qp=" + std::to_string(qp) + cl,
                         stock(hfdraco::StockMethod::kSequential, qp), nullptr});
    }
  }
  if (o.heightfield) {
    for (double bpp : o.bpps) for (auto colour_codec : o.colour_codecs) for (auto normals : o.normals_modes) for (int level : o.hf_levels) {
      hfdraco::HeightFieldEncoderOptions ho;
      ho.bits_per_point = bpp;
      ho.compression_level = level;
      ho.colour_codec = colour_codec == Options::ColourRow::kDraco
                            ? hfdraco::HeightFieldEncoderOptions::ColourCodec::kDraco
                            : hfdraco::HeightFieldEncoderOptions::ColourCodec::kHeightField;
      const bool drop_colours = colour_codec == Options::ColourRow::kNone;
      ho.normals = normals;
      ho.threads = o.threads;
      // The bench measures every decoded file itself: the report's figures are not needed.
      ho.measure_all_errors = false;
      ho.progress = [progress](const hfdraco::EncodeProgress &p) {
        if (*progress) (*progress)(p);
      };
      const std::string level_param =
          o.hf_levels.size() > 1 || level != 7 ? " cl=" + std::to_string(level) : "";
      char params[80];
      std::snprintf(params, sizeof(params), "bpp=%g%s%s%s", bpp,
                    with_colour && o.colour_codecs.size() > 1
                        ? (colour_codec == Options::ColourRow::kDraco  ? " col=draco"
                           : colour_codec == Options::ColourRow::kNone ? " col=none"
                                                                       : " col=grid")
                        : "",
                    o.normals_modes.size() > 1
                        ? (normals == hfdraco::HeightFieldEncoderOptions::NormalsMode::kDerived
                               ? " n=derived"
                               : " n=coded")
                        : "",
                    level_param.c_str());
      auto with_faces_of = [ho, reference]() {
        hfdraco::HeightFieldEncoderOptions with_faces = ho;
        with_faces.reference_mesh = reference->mesh;
        with_faces.reference_surface = reference->surface;
        return with_faces;
      };
      auto handed_over = [with_faces_of, drop_colours](std::unique_ptr<draco::PointCloud> pc,
                                                      draco::EncoderBuffer *out) {
        while (drop_colours && pc->NumNamedAttributes(draco::GeometryAttribute::COLOR) > 0)
          pc->DeleteAttribute(pc->GetNamedAttributeId(draco::GeometryAttribute::COLOR));
        return hfdraco::EncodeHeightField(std::move(pc), with_faces_of(), out);
      };
      configs.push_back(
          {"heightfield", params,
           [with_faces_of, drop_colours](const draco::PointCloud &pc, draco::EncoderBuffer *out,
                                         std::vector<std::pair<std::string, std::string>> *extra) {
             const hfdraco::HeightFieldEncoderOptions with_faces = with_faces_of();
             hfdraco::HeightFieldEncodeReport report;
             draco::PointCloud geometry_only;
             if (drop_colours) {
               geometry_only.Copy(pc);
               while (geometry_only.NumNamedAttributes(draco::GeometryAttribute::COLOR) > 0)
                 geometry_only.DeleteAttribute(
                     geometry_only.GetNamedAttributeId(draco::GeometryAttribute::COLOR));
             }
             const draco::Status status =
                 hfdraco::EncodeHeightField(drop_colours ? geometry_only : pc, with_faces, out,
                                            &report);
             if (status.ok() && extra) {
               extra->clear();
               extra->emplace_back("patches", std::to_string(report.patches));
               extra->emplace_back("container_bits", std::to_string(report.container_bits));
               extra->emplace_back("header_bits", std::to_string(report.stream_header_bits));
               extra->emplace_back("param_bits", std::to_string(report.patch_header_bits));
               extra->emplace_back("mask_bits", std::to_string(report.mask_bits));
               extra->emplace_back("layer_bits", std::to_string(report.layer_bits));
               extra->emplace_back("layer_points", std::to_string(report.layer_points));
               extra->emplace_back("wavelet_bits", std::to_string(report.wavelet_header_bits +
                                                                  report.wavelet_bits));
               extra->emplace_back("colour_bits", std::to_string(report.colour_bits));
             }
             return status;
           },
           handed_over});
    }
  }
  return configs;
}

}  // namespace

int main(int argc, char **argv) {
  Options options;
  const int parsed = ParseArgs(argc, argv, &options);
  if (parsed >= 0) return parsed;
  if (!options.scaling.empty()) {
    hfbench::ScalingOptions scaling;
    scaling.millions = options.scaling;
    if (options.bpp_given) scaling.bits_per_point = options.bpps[0];
    scaling.sampling_scale = options.scaling_scale;
    scaling.threads = options.threads;
    scaling.compression_level = options.compression_level;
    scaling.heightfield_level = options.hf_levels[0];
    scaling.measure_memory = options.measure_memory;
    scaling.csv_path = options.csv_path;
    scaling.svg_path = options.svg_path;
    return hfbench::RunScaling(scaling);
  }

  hfdraco::GeometryReadOptions read_options;
  read_options.as_point_cloud = true;
  std::vector<std::string> input_notes;  // LAS input: what was read, the origin subtracted
  read_options.notes = &input_notes;
  auto maybe_pc = hfdraco::ReadGeometryFile(options.input, read_options);
  if (!maybe_pc.ok()) {
    std::fprintf(stderr, "Error: cannot read %s: %s\n", options.input.c_str(),
                 maybe_pc.status().error_msg());
    return 1;
  }
  for (const std::string &note : input_notes) {
    std::fprintf(stderr, "hfdraco_bench: %s: %s\n", options.input.c_str(), note.c_str());
  }
  std::unique_ptr<draco::PointCloud> pc = std::move(maybe_pc).value();
  if (options.skip_generic) {
    while (pc->NumNamedAttributes(draco::GeometryAttribute::GENERIC) > 0)
      pc->DeleteAttribute(pc->GetNamedAttributeId(draco::GeometryAttribute::GENERIC));
  }
  if (options.paint_colours) hftools::PaintColours(pc.get());
  const draco::Status valid = hfdraco::ValidateInputGeometry(*pc);
  if (!valid.ok()) {
    std::fprintf(stderr, "Error: %s: %s\n", options.input.c_str(), valid.error_msg());
    return 1;
  }
  auto maybe_original = hfdraco::ExtractPositions(*pc);
  if (!maybe_original.ok()) {
    std::fprintf(stderr, "Error: %s: %s\n", options.input.c_str(),
                 maybe_original.status().error_msg());
    return 1;
  }
  hf::PointList original = std::move(maybe_original).value();
  std::printf("hfdraco_bench: %s, %zu points, bbox diagonal %.6g, %d run(s) per configuration\n\n",
              options.input.c_str(), original.size(), hf::ComputeBoundingBox(original).diagonal(),
              options.runs);
  // Not beside the memory pass's children (24 bytes per point that no encode holds): taken
  // again from the cloud for the metrics.
  hf::PointList().swap(original);
  // Peak memory first: a child process inherits the parent's resident pages, so measure before
  // the input's faces and the mesh hierarchy below are read and built (they would count in every
  // configuration).
  HeightFieldReference reference;
  // Progress on stderr: a line per configuration as it finishes, in each pass, and the
  // progress of long encodes (the memory pass shows it from the child processes).
  hftools::ProgressLine progress("hfdraco_bench");
  EncodeProgressFn encode_progress;
  const std::vector<CodecConfig> configs =
      BuildConfigs(options, &reference, &encode_progress,
                   pc->GetNamedAttribute(draco::GeometryAttribute::COLOR) != nullptr);
  auto row_label = [&](const char *pass, size_t c) {
    return "hfdraco_bench: " + std::string(pass) + "[" + std::to_string(c + 1) + "/" +
           std::to_string(configs.size()) + "] " + configs[c].codec + " " + configs[c].params;
  };
  std::vector<double> peak_mib(configs.size(), -1.0);
  if (options.measure_memory) {
    if (!options.quiet) {
      encode_progress = [&progress](const hfdraco::EncodeProgress &p) {
        progress.Update(hftools::DescribeEncodeStage(p), p.fraction);
        if (p.fraction >= 1.0) progress.Clear();  // in the child: before it exits
      };
    }
    for (size_t c = 0; c < configs.size(); ++c) {
      progress.Restart(row_label("memory ", c));
      const double t0 = NowMs();
      peak_mib[c] = MeasurePeakMib(configs[c], &pc, options.input, options.threads, &reference);
      char line[96];
      std::snprintf(line, sizeof(line), ": peak %.1f MiB (%.2f s)", peak_mib[c],
                    (NowMs() - t0) / 1000.0);
      if (!options.quiet) progress.Message(row_label("memory ", c) + line);
    }
  }
  original = hfdraco::ExtractPositions(*pc).value();  // it succeeded above
  std::unique_ptr<draco::PointCloud> reference_geometry;
  {
    auto read = hfdraco::ReadGeometryFile(options.input);
    if (read.ok()) {
      reference_geometry = std::move(read).value();
      reference.mesh = hfdraco::AsMesh(reference_geometry.get());
      if (reference.mesh != nullptr && reference.mesh->num_faces() == 0) reference.mesh = nullptr;
    }
  }
  // The timed pass: a run's share of a row's progress, the rest for decoding and measuring.
  int runs_done = 0;
  if (!options.quiet) {
    encode_progress = [&](const hfdraco::EncodeProgress &p) {
      const std::string run = options.runs > 1 ? "run " + std::to_string(runs_done + 1) + "/" +
                                                      std::to_string(options.runs) + " "
                                                : "";
      progress.Update(run + hftools::DescribeEncodeStage(p),
                      0.9 * (runs_done + p.fraction) / options.runs);
      if (p.fraction >= 1.0) ++runs_done;
    };
  }
  // Same terminal for stdout and stderr: the table row is that line already.
  const bool rows_on_stderr_terminal = isatty(STDOUT_FILENO) && isatty(STDERR_FILENO);

  // The exact mesh error needs the input's faces: read it once more, as a mesh.
  hf::TriangleMeshDistance mesh_distance;
  {
    auto mesh_read = hfdraco::ReadGeometryFile(options.input);
    auto mesh = mesh_read.ok() ? hfdraco::ExtractTriangleMesh(*mesh_read.value())
                               : draco::StatusOr<hf::TriangleMesh>(mesh_read.status());
    if (mesh.ok() && !mesh.value().faces.empty()) {
      auto built = hf::TriangleMeshDistance::Build(
          mesh.value().vertices, mesh.value().faces, options.threads,
          hf::TriangleMeshDistance::FaceIndices::kDropped);
      if (!built.ok()) {
        std::fprintf(stderr, "Error: %s: %s\n", options.input.c_str(),
                     built.status().message().c_str());
        return 1;
      }
      mesh_distance = std::move(built).value();
    }
  }
  const bool with_mesh = !mesh_distance.empty();
  if (with_mesh) {
    std::printf("e_mesh_sym: exact error against the input's %zu triangles (%zu degenerate "
                "skipped), docs/metrics.md\n\n",
                mesh_distance.faces_used(), mesh_distance.faces_skipped());
  } else {
    std::printf("no e_mesh_sym column: the input has no (usable) faces\n\n");
  }
  // Colour PSNR columns where the input has colours (each decoded file then is measured if
  // it has them too).
  const hf::PointList original_colours = hfdraco::ExtractColours(*pc);
  const bool with_color = !original_colours.empty();
  if (with_color)
    std::printf("Y, Cb, Cr: MPEG colour PSNR (BT.709, nearest point both ways), docs/metrics.md\n\n");
  std::printf("%s", hfbench::FormatTableHeader(with_mesh, with_color).c_str());
  std::fflush(stdout);

  hf::MetricsOptions metrics_options;
  metrics_options.threads = options.threads;
  if (with_mesh) metrics_options.original_mesh_distance = &mesh_distance;
  std::vector<hfbench::BenchRow> rows;
  int failures = 0;
  for (size_t c = 0; c < configs.size(); ++c) {
    const CodecConfig &config = configs[c];
    hfbench::BenchRow row;
    row.codec = config.codec;
    row.params = config.params;
    row.points_in = original.size();
    progress.Restart(row_label("", c));
    runs_done = 0;
    std::vector<double> enc_ms, dec_ms;
    draco::EncoderBuffer encoded;
    draco::Status status = draco::OkStatus();
    for (int r = 0; r < options.runs && status.ok(); ++r) {
      draco::EncoderBuffer buffer;
      row.extra.clear();
      const double t0 = NowMs();
      status = config.encode(*pc, &buffer, &row.extra);
      enc_ms.push_back(NowMs() - t0);
      if (r == 0) encoded.buffer()->swap(*buffer.buffer());
    }
    std::unique_ptr<draco::PointCloud> decoded;
    for (int r = 0; r < options.runs && status.ok(); ++r) {
      draco::DecoderBuffer in;
      in.Init(encoded.data(), encoded.size());
      const double t0 = NowMs();
      auto maybe = hfdraco::DecodeGeometry(&in);
      dec_ms.push_back(NowMs() - t0);
      if (!maybe.ok()) {
        status = maybe.status();
      } else if (r == 0) {
        decoded = std::move(maybe).value();
      }
    }
    if (!status.ok()) progress.Clear();  // before the row (terminal)
    if (!status.ok()) {
      std::printf("%-12s %-22s FAILED: %s\n", row.codec.c_str(), row.params.c_str(),
                  status.error_msg());
      ++failures;
      continue;
    }
    auto decoded_points = hfdraco::ExtractPositions(*decoded);
    if (!decoded_points.ok()) {
      std::printf("%-12s %-22s FAILED: %s\n", row.codec.c_str(), row.params.c_str(),
                  decoded_points.status().error_msg());
      ++failures;
      continue;
    }
    if (!options.quiet) progress.Update("measuring", 0.9);
    auto errors = hf::ComputeGeometryErrors(original, decoded_points.value(), metrics_options);
    const double row_seconds = progress.Elapsed();
    progress.Clear();  // before the row (terminal)
    if (!errors.ok()) {
      std::printf("%-12s %-22s FAILED (metrics): %s\n", row.codec.c_str(), row.params.c_str(),
                  errors.status().message().c_str());
      ++failures;
      continue;
    }
    row.bytes = encoded.size();
    row.bpp = 8.0 * static_cast<double>(row.bytes) / static_cast<double>(original.size());
    row.e_units = errors.value().e_units;
    row.psnr = errors.value().psnr;
    row.has_mesh = errors.value().has_mesh;
    row.e_mesh_sym_units = errors.value().e_mesh_sym_units;
    row.d1_psnr = errors.value().d1_psnr;
    row.d2_psnr = errors.value().d2_psnr;
    if (with_color) {
      const hf::PointList decoded_colours = hfdraco::ExtractColours(*decoded);
      if (!decoded_colours.empty()) {
        auto colour = hf::ComputeColourErrors(original, original_colours, decoded_points.value(),
                                              decoded_colours, options.threads);
        if (!colour.ok()) {
          std::printf("%-12s %-22s FAILED (colour metrics): %s\n", row.codec.c_str(),
                      row.params.c_str(), colour.status().message().c_str());
          ++failures;
          continue;
        }
        row.has_color = true;
        row.color_psnr = colour.value().psnr;
      }
    }
    row.points_out = decoded->num_points();
    row.encode_ms = Median(enc_ms);
    row.decode_ms = Median(dec_ms);
    row.peak_mib = peak_mib[c];
    std::printf("%s\n", hfbench::FormatTableRow(row, with_mesh, with_color).c_str());
    std::fflush(stdout);
    if (!options.quiet && !rows_on_stderr_terminal) {
      char line[192];
      std::snprintf(line, sizeof(line),
                    ": %.4f bpp, E_rms %.3f (PSNR %.2f dB), encode %.2f s, row %.1f s",
                    row.bpp, row.e_units, row.psnr, row.encode_ms / 1000.0, row_seconds);
      progress.Message(row_label("", c) + line);
    }
    rows.push_back(row);
  }
  if (!options.csv_path.empty() && !hfbench::WriteCsv(options.csv_path, rows)) {
    std::fprintf(stderr, "Error: cannot write %s\n", options.csv_path.c_str());
    return 1;
  }
  if (!options.svg_path.empty()) {
    const std::string name = options.input.substr(options.input.find_last_of('/') + 1);
    if (!hfbench::WriteRateDistortionSvg(options.svg_path,
                                         "Rate-distortion on " + name + " (" +
                                             std::to_string(original.size()) + " points)",
                                         rows)) {
      std::fprintf(stderr, "Error: cannot write %s\n", options.svg_path.c_str());
      return 1;
    }
  }
  return failures == 0 ? 0 : 1;
}
