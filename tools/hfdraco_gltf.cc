// hfdraco_gltf: compresses the point clouds of a glTF asset with the height-field method (or
// Draco's kd-tree / sequential methods) and expands them back to plain glTF.
//
//   hfdraco_gltf compress IN OUT [flags]   IN: .gltf, .glb, or .ply/.obj/.las/.drc (wrapped)
//   hfdraco_gltf expand IN OUT [flags]     back to core glTF 2.0
//   hfdraco_gltf wrap IN OUT [flags]       a point-cloud file as plain glTF
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "draco/io/file_utils.h"
#include "draco_ext/geometry_io.h"
#include "draco_ext/gltf_compress.h"
#include "draco_ext/gltf_document.h"
#include "draco_ext/gltf_expand.h"
#include "draco_ext/gltf_point_cloud.h"
#include "heightfield_flags.h"
#include "hfcore/heap.h"
#include "hfdraco/hfdraco.h"
#include "progress_line.h"

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitUsageError = 2;

enum Command { kCompress = 1, kExpand = 2, kWrap = 4 };
constexpr int kAllCommands = kCompress | kExpand | kWrap;

struct ToolOptions {
  int command = 0;
  std::string command_name;
  std::string input;
  std::string output;
  std::string method = "heightfield";
  hfdraco::GltfCompressOptions compress;
  hfdraco::GltfSaveOptions save;
  bool rate_given = false;
  bool quiet = false;
};

// One flag. `commands` lists where it applies; `method` is nullptr, "heightfield" or "stock"
// (kd_tree and sequential), checked after all flags are read so that order does not matter.
struct FlagSpec {
  const char *name;
  const char *value_name;  // nullptr for a switch
  const char *help;
  int commands;
  const char *method;
  std::function<std::string(const std::string &value, ToolOptions *options)> apply;
};

using hftools::ParseInt;

// -qt, -qn, -qg, -cl reach both the stock encoder and the height field's other attributes.
std::function<std::string(const std::string &, ToolOptions *)> SetAttributeBits(
    int hfdraco::StockEncodeOptions::*stock, int hfdraco::HeightFieldEncoderOptions::*heightfield,
    int max_value) {
  return [stock, heightfield, max_value](const std::string &v, ToolOptions *o) -> std::string {
    int bits = 0;
    if (!ParseInt(v, &bits) || bits < 0 || bits > max_value) {
      return "expects an integer in [0, " + std::to_string(max_value) + "]";
    }
    o->compress.stock.*stock = bits;
    o->compress.heightfield.*heightfield = bits;
    return "";
  };
}

std::vector<FlagSpec> MakeFlags() {
  std::vector<FlagSpec> flags{
      {"-method", "<name>",
       "heightfield (default): this project's codec, stream in the vendor\n"
       "                        extension HFDRACO_point_cloud_compression; kd_tree | sequential:\n"
       "                        Draco's stock methods in KHR_draco_mesh_compression (which\n"
       "                        formally covers triangles only, see docs/gltf_extension.md).",
       kCompress, nullptr,
       [](const std::string &v, ToolOptions *o) {
         hfdraco::GltfPointCloudMethod method;
         if (!hfdraco::ParseGltfPointCloudMethod(v, &method)) {
           return std::string("must be heightfield, kd_tree or sequential");
         }
         o->method = v;
         o->compress.method = method;
         return std::string();
       }},
  };
  // The height-field flags shared with hfdraco_encoder.
  for (const hftools::HeightFieldFlag &f : hftools::HeightFieldFlags()) {
    flags.push_back({f.name, f.value_name, f.help, kCompress, "heightfield",
                     [apply = f.apply](const std::string &v, ToolOptions *o) {
                       return apply(v, {&o->compress.heightfield, &o->rate_given});
                     }});
  }
  std::vector<FlagSpec> own{
      {"-qp", "<value>", "quantization bits for positions, default=11.", kCompress, "stock",
       [](const std::string &v, ToolOptions *o) {
         int bits = 0;
         if (!ParseInt(v, &bits) || bits < 0 || bits > 30) {
           return std::string("expects an integer in [0, 30]");
         }
         o->compress.stock.position_quantization_bits = bits;
         return std::string();
       }},
      {"-qt", "<value>", "quantization bits for texture coordinates, default=10.", kCompress,
       nullptr,
       SetAttributeBits(&hfdraco::StockEncodeOptions::tex_coord_quantization_bits,
                        &hfdraco::HeightFieldEncoderOptions::tex_coord_quantization_bits, 30)},
      {"-qn", "<value>", "quantization bits for normals, default=8.", kCompress, nullptr,
       SetAttributeBits(&hfdraco::StockEncodeOptions::normal_quantization_bits,
                        &hfdraco::HeightFieldEncoderOptions::normal_quantization_bits, 30)},
      {"-qg", "<value>", "quantization bits for generic attributes, default=8.", kCompress,
       nullptr,
       SetAttributeBits(&hfdraco::StockEncodeOptions::generic_quantization_bits,
                        &hfdraco::HeightFieldEncoderOptions::generic_quantization_bits, 30)},
      {"-cl", "<value>", "compression level [0-10], default=7.", kCompress, nullptr,
       SetAttributeBits(&hfdraco::StockEncodeOptions::compression_level,
                        &hfdraco::HeightFieldEncoderOptions::compression_level, 10)},
      {"-embed_buffers", nullptr, ".gltf output: the buffer as a data: URI.", kAllCommands,
       nullptr,
       [](const std::string &, ToolOptions *o) {
         o->save.buffer_storage = hfdraco::GltfBufferStorage::kEmbedded;
         return std::string();
       }},
      {"-external_buffers", nullptr, ".gltf output: the buffer in <OUT stem>.bin.", kAllCommands,
       nullptr,
       [](const std::string &, ToolOptions *o) {
         o->save.buffer_storage = hfdraco::GltfBufferStorage::kExternal;
         return std::string();
       }},
      {"-quiet", nullptr,
       "no progress lines on stderr (progress of a height-field encode:\n"
       "                        from 1 s on, one updating line on a terminal, in a log a\n"
       "                        line per 10 % or 10 s; stage times).",
       kAllCommands, nullptr,
       [](const std::string &, ToolOptions *o) {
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
  std::printf(
      "Usage: hfdraco_gltf compress IN OUT [flags]\n"
      "       hfdraco_gltf expand IN OUT [flags]\n"
      "       hfdraco_gltf wrap IN OUT [flags]\n\n"
      "compress  codes every POINTS primitive of IN; IN is .gltf or .glb, or a point-cloud\n"
      "          file (.ply, .obj, .las, .drc) wrapped as a one-node glTF point cloud first.\n"
      "          Everything else in the asset passes through unchanged.\n"
      "expand    decodes HFDRACO_point_cloud_compression and KHR_draco_mesh_compression\n"
      "          primitives back to plain accessors: the result is core glTF 2.0.\n"
      "wrap      writes a point-cloud file (.ply, .obj, .las, .drc) as an uncompressed glTF point "
      "cloud.\n"
      "OUT is .gltf or .glb. A .gltf keeps its buffer as the input did (embedded data: URI\n"
      "or external .bin) unless -embed_buffers or -external_buffers says otherwise.\n"
      "With -method heightfield, -bpp applies to each point-cloud stream and -bytes to all\n"
      "streams together (shared out by point count).\n\n"
      "Flags:\n"
      "  -h | -?               show help.\n");
  for (const FlagSpec &flag : Flags()) {
    std::string left = std::string(flag.name) + (flag.value_name ? " " : "") +
                       (flag.value_name ? flag.value_name : "");
    if (left.size() < 22) left.resize(22, ' ');
    std::printf("  %s%s%s\n", left.c_str(), left.size() > 22 ? " " : "", flag.help);
    std::string where;
    if (flag.commands == kCompress) where = "compress";
    if (flag.method != nullptr) {
      where += std::string(" -method ") +
               (std::string(flag.method) == "stock" ? "kd_tree|sequential" : flag.method);
    }
    if (!where.empty()) std::printf("                        (only with %s)\n", where.c_str());
  }
}

enum class ParseResult { kRun, kHelp, kError };

ParseResult ParseArguments(int argc, char **argv, ToolOptions *options, std::string *error) {
  std::vector<std::string> positional;
  std::vector<const FlagSpec *> used;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "-?" || arg == "--help") return ParseResult::kHelp;
    if (arg.empty() || arg[0] != '-') {
      positional.push_back(arg);
      continue;
    }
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
      *error = arg + (value.empty() ? "" : " " + value) + ": " + problem;
      return ParseResult::kError;
    }
    used.push_back(spec);
  }
  if (positional.empty()) {
    *error = "no command: compress, expand or wrap";
    return ParseResult::kError;
  }
  options->command_name = positional[0];
  if (positional[0] == "compress") {
    options->command = kCompress;
  } else if (positional[0] == "expand") {
    options->command = kExpand;
  } else if (positional[0] == "wrap") {
    options->command = kWrap;
  } else {
    *error = "unknown command '" + positional[0] + "' (compress, expand or wrap)";
    return ParseResult::kError;
  }
  if (positional.size() != 3) {
    *error = options->command_name + " needs IN and OUT" +
             (positional.size() > 3 ? std::string(", got more: '") + positional[3] + "'" : "");
    return ParseResult::kError;
  }
  options->input = positional[1];
  options->output = positional[2];
  const bool stock = options->method != "heightfield";
  for (const FlagSpec *spec : used) {
    if ((spec->commands & options->command) == 0) {
      *error = std::string(spec->name) + " does not apply to " + options->command_name;
      return ParseResult::kError;
    }
    if (spec->method == nullptr) continue;
    if ((std::string(spec->method) == "stock") != stock) {
      *error = std::string(spec->name) + " only applies to -method " +
               (std::string(spec->method) == "stock" ? "kd_tree or sequential" : spec->method);
      return ParseResult::kError;
    }
  }
  const std::string out_extension = hfdraco::LowerCaseExtension(options->output);
  if (out_extension != "gltf" && out_extension != "glb") {
    *error = "OUT must be a .gltf or .glb file: " + options->output;
    return ParseResult::kError;
  }
  return ParseResult::kRun;
}

int Fail(const std::string &message) {
  std::fprintf(stderr, "hfdraco_gltf: error: %s\n", message.c_str());
  return kExitFailure;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool IsGltfPath(const std::string &path) {
  const std::string extension = hfdraco::LowerCaseExtension(path);
  return extension == "gltf" || extension == "glb";
}

draco::StatusOr<hfdraco::GltfDocument> LoadInput(const ToolOptions &options) {
  if (IsGltfPath(options.input)) {
    if (options.command == kWrap) {
      return draco::Status(
          draco::Status::INVALID_PARAMETER,
          "wrap reads point-cloud files (.ply, .obj, .drc); " + options.input + " is glTF already");
    }
    return hfdraco::LoadGltfFile(options.input);
  }
  if (options.command == kExpand) {
    return draco::Status(draco::Status::INVALID_PARAMETER,
                         "expand reads .gltf or .glb files, not " + options.input);
  }
  hfdraco::GeometryReadOptions read;
  read.as_point_cloud = true;
  std::vector<std::string> input_notes;  // LAS input: what was read, the origin subtracted
  read.notes = &input_notes;
  DRACO_ASSIGN_OR_RETURN(std::unique_ptr<draco::PointCloud> cloud,
                         hfdraco::ReadGeometryFile(options.input, read));
  if (!options.quiet) {
    for (const std::string &note : input_notes) {
      std::fprintf(stderr, "hfdraco_gltf: %s: %s\n", options.input.c_str(), note.c_str());
    }
  }
  const draco::Status valid = hfdraco::ValidateInputGeometry(*cloud);
  if (!valid.ok())
    return draco::Status(valid.code(), options.input + ": " + valid.error_msg_string());
  auto wrapped = hfdraco::WrapPointCloudAsGltf(*cloud);
  if (!wrapped.ok()) {
    return draco::Status(wrapped.status().code(),
                         options.input + ": " + wrapped.status().error_msg_string());
  }
  return wrapped;
}

void PrintReport(const hfdraco::GltfPipelineReport &report) {
  for (const hfdraco::GltfPrimitiveReport &p : report.primitives) {
    std::printf("  %s: %s", p.pointer.c_str(), p.action.c_str());
    if (p.stream_bytes > 0) {
      if (p.input_points > 0) {
        std::printf(
            ", %zu -> %zu points, stream %zu bytes (%.4f bits per input point)", p.input_points,
            p.output_points, p.stream_bytes,
            8.0 * static_cast<double>(p.stream_bytes) / static_cast<double>(p.input_points));
      } else {
        std::printf(", %zu points from a %zu-byte stream", p.output_points, p.stream_bytes);
      }
    }
    std::printf("\n");
  }
  for (const std::string &warning : report.warnings) {
    std::fprintf(stderr, "hfdraco_gltf: warning: %s\n", warning.c_str());
  }
}

}  // namespace

int main(int argc, char **argv) {
  hf::UseOneHeapArena();  // hfcore/heap.h
  ToolOptions options;
  std::string error;
  switch (ParseArguments(argc, argv, &options, &error)) {
    case ParseResult::kHelp:
      PrintUsage();
      return 0;
    case ParseResult::kError:
      std::fprintf(stderr, "hfdraco_gltf: error: %s\nRun 'hfdraco_gltf -h' for the flags.\n",
                   error.c_str());
      return kExitUsageError;
    case ParseResult::kRun:
      break;
  }
  // One progress job per point-cloud stream (each encode runs from 0 to 1); the state lives
  // here because the pipeline copies the options for every stream.
  hftools::ProgressLine progress("hfdraco_gltf");
  int streams_done = 0;
  bool stream_done = false;
  if (!options.quiet && options.command == kCompress && options.method == "heightfield") {
    options.compress.heightfield.log = [&progress](const std::string &line) {
      progress.Message(line);
    };
    options.compress.heightfield.progress = [&](const hfdraco::EncodeProgress &p) {
      if (stream_done) {
        stream_done = false;
        progress.Restart("hfdraco_gltf: point cloud " + std::to_string(streams_done + 1));
      }
      progress.Update(hftools::DescribeEncodeStage(p), p.fraction);
      if (p.fraction >= 1.0) {
        progress.Finish();
        stream_done = true;
        ++streams_done;
      }
    };
  }
  const draco::Status output_ok = hfdraco::PrepareOutputPath(options.output);
  if (!output_ok.ok()) return Fail(output_ok.error_msg_string());

  const auto start = std::chrono::steady_clock::now();
  auto loaded = LoadInput(options);
  if (!loaded.ok()) return Fail(loaded.status().error_msg_string());
  hfdraco::GltfDocument document = std::move(loaded).value();
  const double load_seconds = SecondsSince(start);

  const auto work_start = std::chrono::steady_clock::now();
  hfdraco::GltfPipelineReport report;
  draco::Status status = draco::OkStatus();
  if (options.command == kCompress) {
    status = hfdraco::CompressGltfPointClouds(options.compress, &document, &report);
  } else if (options.command == kExpand) {
    status = hfdraco::ExpandGltf(&document, &report);
  }
  progress.Clear();  // a line left by a failed encode, before the message
  if (!status.ok()) return Fail(options.input + ": " + status.error_msg_string());
  const double work_seconds = SecondsSince(work_start);

  const auto save_start = std::chrono::steady_clock::now();
  const draco::Status saved = hfdraco::SaveGltfFile(document, options.output, options.save);
  if (!saved.ok()) return Fail(saved.error_msg_string());
  const double save_seconds = SecondsSince(save_start);

  std::printf("Input:  %s (%zu bytes)\n", options.input.c_str(), draco::GetFileSize(options.input));
  PrintReport(report);
  std::printf("Output: %s (%zu bytes)\n", options.output.c_str(),
              draco::GetFileSize(options.output));
  std::printf("Time: %.3f s (load %.3f, %s %.3f, save %.3f)\n", SecondsSince(start), load_seconds,
              options.command_name.c_str(), work_seconds, save_seconds);
  return 0;
}
