// hfdraco_encoder: draco_encoder's command line (same flags, same defaults, byte-identical output
// for the stock methods) plus -method. Unlike draco_encoder, unknown flags, missing or malformed
// values are errors.
#include <cerrno>
#include <cmath>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "draco/core/encoder_buffer.h"
#include "draco/io/file_utils.h"
#include "draco/mesh/mesh.h"
#include "draco_ext/decode.h"
#include "draco_ext/geometry_io.h"
#include "draco_ext/las_reader.h"
#include "draco_ext/stock_encode.h"
#include "heightfield_flags.h"
#include "hfcore/heap.h"
#include "hfdraco/hfdraco.h"
#include "progress_line.h"

namespace {

constexpr int kExitUsageError = 2;
constexpr int kExitFailure = 1;

struct EncoderToolOptions {
  std::string input;
  std::string output;  // default: <input>.drc, as draco_encoder
  // "" = Draco's own choice; otherwise the -method name. A non-stock method (e.g. "heightfield")
  // is accepted by the -method flag and dispatched in EncodeWithSelectedMethod.
  std::string method;
  hfdraco::GeometryReadOptions read;
  hfdraco::StockEncodeOptions stock;
  // -method heightfield
  hfdraco::HeightFieldEncoderOptions heightfield;
  bool rate_given = false;  // one of -bpp, -bytes, -psnr, -all_bitplanes
  std::string dump_resampled;
  bool quiet = false;
};

constexpr char kHeightField[] = "heightfield";

// One command-line flag. `method` is nullptr for flags every method accepts, or the one method
// the flag belongs to (checked once all flags are read, so that flag order does not matter).
struct FlagSpec {
  const char *name;
  const char *value_name;  // nullptr for a switch
  const char *help;
  const char *method;
  // Applies the flag; `value` is empty for switches. Returns "" or an error message.
  std::function<std::string(const std::string &value, EncoderToolOptions *options)> apply;
};

using hftools::ParseInt;

std::function<std::string(const std::string &, EncoderToolOptions *)> SetInt(
    int hfdraco::StockEncodeOptions::*field) {
  return [field](const std::string &value, EncoderToolOptions *options) -> std::string {
    if (!ParseInt(value, &(options->stock.*field))) return "expects an integer";
    return "";
  };
}

std::vector<FlagSpec> MakeFlags() {
  std::vector<FlagSpec> flags{
      {"-i", "<input>", "input file (.ply, .obj, .stl, .gltf, .glb, .las or .drc).", nullptr,
       [](const std::string &v, EncoderToolOptions *o) {
         o->input = v;
         return std::string();
       }},
      {"-o", "<output>", "output file name, default=<input>.drc.", nullptr,
       [](const std::string &v, EncoderToolOptions *o) {
         o->output = v;
         return std::string();
       }},
      {"-point_cloud", nullptr, "forces the input to be encoded as a point cloud.", nullptr,
       [](const std::string &, EncoderToolOptions *o) {
         o->read.as_point_cloud = true;
         o->stock.encode_as_point_cloud = true;
         return std::string();
       }},
      {"-method", "<name>",
       "encoding method: heightfield | kd_tree | sequential for point\n"
       "                        clouds, edgebreaker | sequential for meshes. Default: Draco's\n"
       "                        choice (sequential at -cl 0; else kd_tree for point clouds whose\n"
       "                        attributes are all quantized, edgebreaker for meshes).\n"
       "                        heightfield = this project's lossy height-field codec\n"
       "                        (Ochotta & Saupe 2004); it ignores -qp (its knobs are -bpp,\n"
       "                        -bytes, -psnr) and codes the points of a mesh only with\n"
       "                        -point_cloud.",
       nullptr,
       [](const std::string &v, EncoderToolOptions *o) {
         if (v == kHeightField) {
           o->method = v;
           return std::string();
         }
         // Non-stock methods are accepted above (before the stock check) and dispatched in
         // EncodeWithSelectedMethod.
         hfdraco::StockMethod method;
         if (!hfdraco::ParseStockMethod(v, &method)) {
           return std::string("must be heightfield, kd_tree, sequential or edgebreaker");
         }
         o->method = v;
         o->stock.method = method;
         return std::string();
       }},
      {"-qp", "<value>", "quantization bits for the position attribute, default=11.", nullptr,
       SetInt(&hfdraco::StockEncodeOptions::position_quantization_bits)},
      {"-qt", "<value>", "quantization bits for the texture coordinate attribute, default=10.",
       nullptr, SetInt(&hfdraco::StockEncodeOptions::tex_coord_quantization_bits)},
      {"-qn", "<value>", "quantization bits for the normal vector attribute, default=8.", nullptr,
       SetInt(&hfdraco::StockEncodeOptions::normal_quantization_bits)},
      {"-qg", "<value>", "quantization bits for any generic attribute, default=8.", nullptr,
       SetInt(&hfdraco::StockEncodeOptions::generic_quantization_bits)},
      {"-cl", "<value>",
       "compression level [0-10], most=10, least=0, default=7.\n"
       "                        With -method heightfield also how much it searches: from 7\n"
       "                        every grid density step and the trials on the best two;\n"
       "                        4-6 trials on the best only; 1-3 no trials; 0 no search\n"
       "                        (one grid density: 3x faster on dragon at 2 bpp, up to\n"
       "                        64 % more error on smooth surfaces; README, effort).",
       nullptr,
       SetInt(&hfdraco::StockEncodeOptions::compression_level)},
      {"--skip", "<ATTRIBUTE>", "skip a given attribute (NORMAL, TEX_COORD, GENERIC).", nullptr,
       [](const std::string &v, EncoderToolOptions *o) {
         if (v == "NORMAL") {
           o->stock.normal_quantization_bits = -1;
         } else if (v == "TEX_COORD") {
           o->stock.tex_coord_quantization_bits = -1;
         } else if (v == "GENERIC") {
           o->stock.generic_quantization_bits = -1;
         } else {
           return std::string("must be NORMAL, TEX_COORD or GENERIC");
         }
         return std::string();
       }},
      {"--metadata", nullptr, "use metadata to encode extra information in mesh files.", nullptr,
       [](const std::string &, EncoderToolOptions *o) {
         o->read.use_metadata = true;
         return std::string();
       }},
      {"-preserve_polygons", nullptr, "encode polygon info as an attribute.", nullptr,
       [](const std::string &, EncoderToolOptions *o) {
         o->read.preserve_polygons = true;
         return std::string();
       }},
  };
  // -method heightfield: the flags shared with hfdraco_gltf, then this tool's own.
  for (const hftools::HeightFieldFlag &f : hftools::HeightFieldFlags()) {
    flags.push_back({f.name, f.value_name, f.help, kHeightField,
                     [apply = f.apply](const std::string &v, EncoderToolOptions *o) {
                       return apply(v, {&o->heightfield, &o->rate_given});
                     }});
  }
  std::vector<FlagSpec> own{
      {"-dump_resampled", "<out.ply>",
       "also write the uncoded resampled points, coloured by patch,\n"
       "                        and print the per-patch table.", kHeightField,
       [](const std::string &v, EncoderToolOptions *o) {
         o->dump_resampled = v;
         return std::string();
       }},
      {"-quiet", nullptr,
       "no progress or stage times on stderr (progress: from 1 s on, one\n"
       "                        updating line on a terminal: stage, percent, seconds;\n"
       "                        in a log a line per 10 % or 10 s).",
       kHeightField,
       [](const std::string &, EncoderToolOptions *o) {
         o->quiet = true;
         return std::string();
       }},
  };
  flags.insert(flags.end(), own.begin(), own.end());
  return flags;
}

const std::vector<FlagSpec> &Flags() {
  static const std::vector<FlagSpec> *const flags = new std::vector<FlagSpec>(MakeFlags());
  return *flags;
}

void PrintUsage() {
  std::printf("Usage: hfdraco_encoder [options] -i input\n\n");
  std::printf("Main options:\n");
  std::printf("  -h | -?               show help.\n");
  for (const FlagSpec &flag : Flags()) {
    std::string left = std::string(flag.name) + (flag.value_name ? " " : "") +
                       (flag.value_name ? flag.value_name : "");
    if (left.size() < 22) left.resize(22, ' ');
    std::printf("  %s%s%s\n", left.c_str(), left.size() > 22 ? " " : "", flag.help);
    if (flag.method) std::printf("                        (only with -method %s)\n", flag.method);
  }
  std::printf(
      "\nUse negative quantization values to skip the specified attribute (not positions).\n"
      "With the same flags the output is byte-identical to draco_encoder (Draco 1.5.5).\n"
      "Unlike draco_encoder, unknown flags and missing or malformed values are errors,\n"
      "and a PLY file without faces is encoded as a point cloud even without -point_cloud\n"
      "(draco_encoder 1.5.5 refuses it); the output equals draco_encoder -point_cloud.\n");
}

enum class ParseResult { kRun, kHelp, kError };

ParseResult ParseArguments(int argc, char **argv, EncoderToolOptions *options, std::string *error) {
  std::vector<const FlagSpec *> method_specific_flags_used;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "-?" || arg == "--help") return ParseResult::kHelp;
    const FlagSpec *spec = nullptr;
    for (const FlagSpec &flag : Flags()) {
      if (arg == flag.name) spec = &flag;
    }
    if (spec == nullptr) {
      *error = "unknown flag '" + arg + "'";
      return ParseResult::kError;
    }
    std::string value;
    if (spec->value_name != nullptr) {
      // A following flag is not taken as a value; negative numbers are values.
      const bool has_value =
          i + 1 < argc && argv[i + 1][0] != '\0' &&
          (argv[i + 1][0] != '-' || (argv[i + 1][1] >= '0' && argv[i + 1][1] <= '9'));
      if (!has_value) {
        *error = "flag " + arg + " needs a value (" + arg + " " + spec->value_name + ")";
        return ParseResult::kError;
      }
      value = argv[++i];
    }
    const std::string problem = spec->apply(value, options);
    if (!problem.empty()) {
      *error = arg + " " + value + ": " + problem;
      return ParseResult::kError;
    }
    if (spec->method != nullptr) method_specific_flags_used.push_back(spec);
  }
  for (const FlagSpec *spec : method_specific_flags_used) {
    if (options->method != spec->method) {
      *error = std::string(spec->name) + " only applies to -method " + spec->method;
      return ParseResult::kError;
    }
  }
  if (options->input.empty()) {
    *error = "no input file: -i <input> is required";
    return ParseResult::kError;
  }
  if (options->output.empty()) options->output = options->input + ".drc";
  return ParseResult::kRun;
}

int Fail(const std::string &message) {
  std::fprintf(stderr, "hfdraco_encoder: error: %s\n", message.c_str());
  return kExitFailure;
}

void AppendQuantization(const char *what, int bits, bool present, bool deleted,
                        std::string *details) {
  if (present) {
    *details += "  " + std::string(what) +
                (bits == 0 ? ": no quantization\n"
                           : ": quantization = " + std::to_string(bits) + " bits\n");
  } else if (deleted) {
    *details += "  " + std::string(what) + ": skipped\n";
  }
}

// The one place that knows the encoding methods. A non-stock method (e.g. "heightfield") gets
// its branch here; `details` receives method-specific summary lines.
draco::Status EncodeHeightFieldMethod(const EncoderToolOptions &options,
                                      std::unique_ptr<draco::PointCloud> input,
                                      draco::EncoderBuffer *out, std::string *details) {
  draco::PointCloud *geometry = input.get();
  const draco::Mesh *mesh = hfdraco::AsMesh(geometry);
  if (mesh && mesh->num_faces() > 0 && !options.read.as_point_cloud) {
    return draco::Status(draco::Status::INVALID_PARAMETER,
                         "heightfield is a point-cloud method: add -point_cloud to encode the "
                         "mesh's vertices (the faces are not coded)");
  }
  // A negative -qg (--skip GENERIC) drops the generic attributes, e.g. a LAS file's intensity
  // and classification, as draco_encoder does for Draco's methods.
  if (options.stock.generic_quantization_bits < 0 &&
      geometry->NumNamedAttributes(draco::GeometryAttribute::GENERIC) > 0) {
    while (geometry->NumNamedAttributes(draco::GeometryAttribute::GENERIC) > 0) {
      geometry->DeleteAttribute(geometry->GetNamedAttributeId(draco::GeometryAttribute::GENERIC));
    }
    *details += "  Generic: skipped\n";
  }
  hfdraco::HeightFieldEncoderOptions ho = options.heightfield;
  // The faces of a mesh input are the surface its vertices sample: read them (-point_cloud
  // dropped them) as the reference of the points metric, prepared here so that the mesh is
  // freed before the encode.
  if (ho.quality_metric == hfdraco::HeightFieldEncoderOptions::QualityMetric::kPoints &&
      (mesh == nullptr || mesh->num_faces() == 0)) {
    hfdraco::GeometryReadOptions read = options.read;
    read.as_point_cloud = false;
    auto reread = hfdraco::ReadGeometryFile(options.input, read);
    if (reread.ok()) {
      const draco::Mesh *faces = hfdraco::AsMesh(reread.value().get());
      if (faces != nullptr && faces->num_faces() > 0) {
        DRACO_ASSIGN_OR_RETURN(ho.reference_surface,
                               hfdraco::MakeReferenceSurface(*faces, ho.threads));
      }
    }
    // What reading and preparing the faces freed goes back to the system: not resident beside
    // the encode (dragon at 2 bpp: ~100 MB of such pages).
    hf::ReleaseFreeHeap();
  }
  ho.normal_quantization_bits = options.stock.normal_quantization_bits;
  ho.tex_coord_quantization_bits = options.stock.tex_coord_quantization_bits;
  ho.generic_quantization_bits = options.stock.generic_quantization_bits;
  ho.compression_level = options.stock.compression_level;
  // Log lines go through the progress line so that on a terminal they print above it.
  hftools::ProgressLine progress("hfdraco_encoder");
  if (!options.quiet) {
    ho.log = [&progress](const std::string &line) { progress.Message(line); };
    ho.progress = [&progress](const hfdraco::EncodeProgress &p) {
      progress.Update(hftools::DescribeEncodeStage(p), p.fraction);
    };
  }
  if (!options.dump_resampled.empty()) {
    DRACO_ASSIGN_OR_RETURN(hfdraco::ResampledHeightFields resampled,
                           hfdraco::ResampleHeightFields(*geometry, ho));
    DRACO_RETURN_IF_ERROR(hfdraco::WriteGeometryFile(*resampled.points, options.dump_resampled));
    std::printf("Resampled (uncoded) points written to %s\n%s\n", options.dump_resampled.c_str(),
                resampled.patch_table.c_str());
  }
  if (!options.quiet) std::fprintf(stderr, "hfdraco_encoder: encoding (height-field method)\n");
  // The attributes other than positions by name (a LAS file's by its own), for a warning
  // below: the cloud is handed over to the encoder, which frees its positions once read.
  std::vector<std::pair<draco::GeometryAttribute::Type, std::string>> attribute_names;
  for (int i = 0; i < geometry->num_attributes(); ++i) {
    const auto type = geometry->attribute(i)->attribute_type();
    if (type == draco::GeometryAttribute::POSITION) continue;
    std::string name = draco::GeometryAttribute::TypeToString(type);
    const draco::AttributeMetadata *m = geometry->GetAttributeMetadataByAttributeId(i);
    std::string label;
    if (m != nullptr && m->GetEntryString(hfdraco::kLasAttributeNameKey, &label))
      name += " " + label;
    attribute_names.emplace_back(type, name);
  }
  geometry = nullptr;
  hfdraco::HeightFieldEncodeReport r;
  DRACO_RETURN_IF_ERROR(hfdraco::EncodeHeightField(std::move(input), ho, out, &r));
  progress.Finish();
  if (!options.quiet) std::fprintf(stderr, "%s", r.geometry_report.c_str());
  char line[256];
  std::snprintf(line, sizeof(line),
                "  Patches: %zu (%zu with fewer wavelet levels), decoded points: %zu, grid "
                "scale %.3g\n",
                r.patches, r.fewer_level_patches, r.output_points, r.sampling_scale);
  *details += line;
  std::snprintf(line, sizeof(line),
                "  Input points: %zu carried by patches, %zu uncovered: %zu to the point layer "
                "(%zu points, cell %.3g, %zu bits), %zu left out; %zu small patches left to "
                "the layer\n",
                r.input_points - r.uncovered_points, r.uncovered_points,
                r.uncovered_points - r.left_out_points, r.layer_points, r.layer_step,
                r.layer_bits, r.left_out_points, r.dropped_patches);
  *details += line;
  if (r.rate_saturated) {
    std::snprintf(line, sizeof(line),
                  "  Note: every bit plane is coded at %.4f bits per point; more would buy "
                  "nothing at this grid density (try a larger -scale)\n",
                  8.0 * r.file_bytes / std::max<size_t>(1, r.input_points));
    *details += line;
  }
  if (r.border_points > 0) {
    std::snprintf(line, sizeof(line),
                  "  Error to the input mesh: %zu points near patch borders %.3f, interior %.3f "
                  "(1e-4 d_B, RMS)\n",
                  r.border_points, r.border_rms_units, r.interior_rms_units);
    *details += line;
  }
  auto db = [](double units) { return units > 0 ? 20.0 * std::log10(1e4 / units) : 0.0; };
  const char *points_name = r.points_against_mesh ? "e_mesh_sym" : "points-to-MLS";
  if (r.target_bits_per_point > 0) {
    if (r.target_met) {
      std::snprintf(line, sizeof(line), "  Target: %.4f bits per input point (met)\n",
                    r.target_bits_per_point);
    } else {
      const size_t smallest = r.smallest_reachable_bytes ? r.smallest_reachable_bytes : r.file_bytes;
      std::snprintf(line, sizeof(line),
                    "  Target: %.4f bits per input point (NOT met: the smallest reachable size is "
                    "%zu bytes, %.4f bits per point, written instead)\n",
                    r.target_bits_per_point, smallest,
                    8.0 * smallest / std::max<size_t>(1, r.input_points));
      std::fprintf(stderr,
                   "hfdraco_encoder: warning: the target of %.4f bits per point cannot be met; "
                   "the smallest reachable size is %zu bytes (%.4f bits per point), written "
                   "instead\n",
                   r.target_bits_per_point, smallest,
                   8.0 * smallest / std::max<size_t>(1, r.input_points));
      // Say what fills the file where it is the attributes Draco codes (a LAS file's
      // intensity and classification: autzen_trim at -bpp 8, 7.8 of the 10.4 bits written).
      const double attribute_bpp = static_cast<double>(r.other_attribute_bits) /
                                   static_cast<double>(std::max<size_t>(1, r.input_points));
      std::string names;
      if (attribute_bpp >= 0.25 * r.target_bits_per_point) {
        for (const auto &[type, name] : attribute_names) {
          if (type == draco::GeometryAttribute::COLOR && r.colour_coded) continue;
          if (type == draco::GeometryAttribute::NORMAL && r.normals_derived) continue;
          names += (names.empty() ? "" : ", ") + name;
        }
      }
      if (!names.empty()) {
        std::fprintf(stderr,
                     "hfdraco_encoder: warning: of those, %.4f bits per point are the attributes "
                     "Draco's coder carries (%s), at -qn/-qt/-qg quantization; drop them with "
                     "--skip (e.g. --skip GENERIC) or quantize them coarser\n",
                     attribute_bpp, names.c_str());
      }
    }
    *details += line;
  } else if (ho.target_psnr > 0) {
    const bool points =
        ho.quality_metric == hfdraco::HeightFieldEncoderOptions::QualityMetric::kPoints;
    std::snprintf(line, sizeof(line),
                  "  Target: PSNR %.2f dB of %s; reached %.3f (1e-4 d_B) = %.2f dB (%s)\n",
                  ho.target_psnr, points ? points_name : "E_rms", r.psnr_metric_units,
                  db(r.psnr_metric_units), r.target_met ? "met" : "NOT met: closest file kept");
    *details += line;
  }
  // Both figures where measured (a PSNR target or a searched grid density, unless
  // -report_errors needed left out the one the encode did not need).
  if (r.measured_e_rms_units > 0 || r.measured_points_units > 0) {
    std::string figures;
    if (r.measured_e_rms_units > 0) {
      std::snprintf(line, sizeof(line), "E_rms (MLS) %.3f = %.2f dB", r.measured_e_rms_units,
                    db(r.measured_e_rms_units));
      figures += line;
    }
    if (r.measured_points_units > 0) {
      std::snprintf(line, sizeof(line), "%s%s %.3f = %.2f dB", figures.empty() ? "" : ", ",
                    points_name, r.measured_points_units, db(r.measured_points_units));
      figures += line;
    }
    *details += "  Measured (1e-4 d_B, up to 40,000 points per direction): " + figures + "\n";
  }
  std::snprintf(line, sizeof(line),
                "  Bits: container+attributes %zu, stream header %zu, plane parameters %zu,\n"
                "        masks %zu, point layer %zu, wavelet headers %zu, wavelet data %zu\n",
                r.container_bits, r.stream_header_bits, r.patch_header_bits, r.mask_bits,
                r.layer_bits, r.wavelet_header_bits, r.wavelet_bits);
  *details += line;
  if (r.colour_coded) {
    std::snprintf(line, sizeof(line),
                  "  Colour (on the grid): %zu bits = %.3f bits per input point (point layer "
                  "%zu);\n        estimated error (6Y+Cb+Cr)/8: coding %.3f, resampling %.3f\n",
                  r.colour_bits, static_cast<double>(r.colour_bits) / r.input_points,
                  r.colour_layer_bits, r.colour_coding_mse, r.colour_resampling_mse);
    *details += line;
  }
  return draco::OkStatus();
}

draco::Status EncodeWithSelectedMethod(const EncoderToolOptions &options,
                                       std::unique_ptr<draco::PointCloud> input,
                                       draco::EncoderBuffer *out, std::string *details) {
  if (options.method == kHeightField)
    return EncodeHeightFieldMethod(options, std::move(input), out, details);
  draco::PointCloud *geometry = input.get();
  hfdraco::StockEncodeReport report;
  DRACO_RETURN_IF_ERROR(hfdraco::StockEncode(options.stock, geometry, out, &report));
  *details += "  Compression level = " + std::to_string(options.stock.compression_level) + "\n";
  AppendQuantization("Positions", options.stock.position_quantization_bits, true, false, details);
  AppendQuantization("Texture coordinates", options.stock.tex_coord_quantization_bits,
                     geometry->NumNamedAttributes(draco::GeometryAttribute::TEX_COORD) > 0,
                     report.tex_coords_deleted, details);
  AppendQuantization("Normals", options.stock.normal_quantization_bits,
                     geometry->NumNamedAttributes(draco::GeometryAttribute::NORMAL) > 0,
                     report.normals_deleted, details);
  AppendQuantization("Generic", options.stock.generic_quantization_bits,
                     geometry->NumNamedAttributes(draco::GeometryAttribute::GENERIC) > 0,
                     report.generic_deleted, details);
  *details +=
      std::string("  Encoded as: ") + (report.encoded_as_mesh ? "mesh" : "point cloud") + "\n";
  return draco::OkStatus();
}

}  // namespace

int main(int argc, char **argv) {
  hf::UseOneHeapArena();  // hfcore/heap.h
  EncoderToolOptions options;
  std::string error;
  switch (ParseArguments(argc, argv, &options, &error)) {
    case ParseResult::kHelp:
      PrintUsage();
      return 0;
    case ParseResult::kError:
      std::fprintf(stderr, "hfdraco_encoder: error: %s\nRun 'hfdraco_encoder -h' for the flags.\n",
                   error.c_str());
      return kExitUsageError;
    case ParseResult::kRun:
      break;
  }
  const draco::Status options_status =
      options.method == kHeightField ? draco::OkStatus()
                                     : hfdraco::ValidateStockEncodeOptions(options.stock);
  if (!options_status.ok()) {
    std::fprintf(stderr, "hfdraco_encoder: error: %s\n", options_status.error_msg());
    return kExitUsageError;
  }

  // A bad output path is reported before any work is done.
  const draco::Status output_ok = hfdraco::PrepareOutputPath(options.output);
  if (!output_ok.ok()) return Fail(output_ok.error_msg_string());

  std::vector<std::string> input_notes;  // LAS input: what was read, the origin subtracted
  hfdraco::GeometryReadOptions read_options = options.read;
  read_options.notes = &input_notes;
  auto read = hfdraco::ReadGeometryFile(options.input, read_options);
  if (!read.ok()) return Fail(read.status().error_msg_string());
  if (!options.quiet) {
    for (const std::string &note : input_notes) {
      std::fprintf(stderr, "hfdraco_encoder: %s: %s\n", options.input.c_str(), note.c_str());
    }
  }
  std::unique_ptr<draco::PointCloud> geometry = std::move(read).value();
  const draco::Status valid = hfdraco::ValidateInputGeometry(*geometry);
  if (!valid.ok()) return Fail(options.input + ": " + valid.error_msg_string());

  const int64_t input_points = geometry->num_points();
  const draco::Mesh *mesh = hfdraco::AsMesh(geometry.get());
  const int64_t input_faces = mesh ? static_cast<int64_t>(mesh->num_faces()) : 0;
  const size_t input_bytes = draco::GetFileSize(options.input);

  draco::EncoderBuffer buffer;
  std::string details;
  const auto start = std::chrono::steady_clock::now();
  const draco::Status encoded =
      EncodeWithSelectedMethod(options, std::move(geometry), &buffer, &details);
  const auto stop = std::chrono::steady_clock::now();
  if (!encoded.ok()) return Fail(encoded.error_msg_string());
  const double encode_ms = std::chrono::duration<double, std::milli>(stop - start).count();

  const draco::Status written =
      hfdraco::WriteBytesToFile(options.output, buffer.data(), buffer.size());
  if (!written.ok()) return Fail(written.error_msg_string());

  std::string method_used = "unknown";
  draco::DecoderBuffer header_buffer;
  header_buffer.Init(buffer.data(), buffer.size());
  auto header = hfdraco::ReadDracoHeader(header_buffer);
  if (header.ok()) method_used = header.value().MethodName();

  std::printf("Input:  %s (%zu bytes): %" PRId64 " points", options.input.c_str(), input_bytes,
              input_points);
  if (input_faces > 0) std::printf(", %" PRId64 " faces", input_faces);
  std::printf("\n");
  std::printf("Encoder options:\n");
  std::printf("  Method: %s (%s)\n", method_used.c_str(),
              options.method.empty() ? "Draco's choice" : "-method");
  std::printf("%s", details.c_str());
  std::printf("Output: %s (%zu bytes)\n", options.output.c_str(), buffer.size());
  std::printf("Encode time: %.3f ms\n", encode_ms);
  std::printf("Bits per input point: %.4f (8 * %zu bytes / %" PRId64 " points)\n",
              8.0 * static_cast<double>(buffer.size()) / static_cast<double>(input_points),
              buffer.size(), input_points);
  return 0;
}
