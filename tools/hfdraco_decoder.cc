// hfdraco_decoder: decodes any .drc (stock Draco or height-field) through hfdraco::DecodeGeometry
// and writes PLY/OBJ (STL for meshes) with Draco's writers, as draco_decoder does.
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "draco/core/decoder_buffer.h"
#include "draco/mesh/mesh.h"
#include "draco_ext/decode.h"
#include "draco_ext/geometry_io.h"
#include "heightfield_flags.h"

namespace {

constexpr int kExitUsageError = 2;
constexpr int kExitFailure = 1;

struct DecoderToolOptions {
  std::string input;
  std::string output;  // default: <input>.ply, as draco_decoder
  int threads = 0;     // height-field files: per-patch work on up to this many (0: all cores)
};

void PrintUsage() {
  std::printf(
      "Usage: hfdraco_decoder [options] -i input.drc\n\n"
      "Main options:\n"
      "  -h | -?               show help.\n"
      "  -i <input>            input .drc file (stock Draco or hfdraco height-field).\n"
      "  -o <output>           output file (.ply, .obj, or .stl for meshes),\n"
      "                        default=<input>.ply.\n"
      "  -threads <n>          worker threads for height-field files, default=all cores\n"
      "                        (the same points for any count).\n"
      "\nUnknown flags and missing values are errors.\n");
}

enum class ParseResult { kRun, kHelp, kError };

ParseResult ParseArguments(int argc, char **argv, DecoderToolOptions *options, std::string *error) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "-?" || arg == "--help") return ParseResult::kHelp;
    if (arg == "-threads") {
      if (i + 1 >= argc || !hftools::ParseInt(argv[i + 1], &options->threads) ||
          options->threads < 1 || options->threads > 1024) {
        *error = "-threads needs an integer in [1, 1024]";
        return ParseResult::kError;
      }
      ++i;
      continue;
    }
    std::string *target = nullptr;
    if (arg == "-i") {
      target = &options->input;
    } else if (arg == "-o") {
      target = &options->output;
    } else {
      *error = "unknown flag '" + arg + "'";
      return ParseResult::kError;
    }
    if (i + 1 >= argc || argv[i + 1][0] == '-' || argv[i + 1][0] == '\0') {
      *error = "flag " + arg + " needs a file name";
      return ParseResult::kError;
    }
    *target = argv[++i];
  }
  if (options->input.empty()) {
    *error = "no input file: -i <input> is required";
    return ParseResult::kError;
  }
  if (options->output.empty()) options->output = options->input + ".ply";
  return ParseResult::kRun;
}

int Fail(const std::string &message) {
  std::fprintf(stderr, "hfdraco_decoder: error: %s\n", message.c_str());
  return kExitFailure;
}

}  // namespace

int main(int argc, char **argv) {
  DecoderToolOptions options;
  std::string error;
  switch (ParseArguments(argc, argv, &options, &error)) {
    case ParseResult::kHelp:
      PrintUsage();
      return 0;
    case ParseResult::kError:
      std::fprintf(stderr, "hfdraco_decoder: error: %s\nRun 'hfdraco_decoder -h' for the flags.\n",
                   error.c_str());
      return kExitUsageError;
    case ParseResult::kRun:
      break;
  }
  // Refuse a bad output name before spending time on decoding.
  const std::string extension = hfdraco::LowerCaseExtension(options.output);
  if (extension != "ply" && extension != "obj" && extension != "stl") {
    return Fail("unsupported output extension '" + options.output + "' (use .ply, .obj or .stl)");
  }

  const draco::Status output_ok = hfdraco::PrepareOutputPath(options.output);
  if (!output_ok.ok()) return Fail(output_ok.error_msg_string());

  auto bytes = hfdraco::ReadInputFileBytes(options.input);
  if (!bytes.ok()) return Fail(bytes.status().error_msg_string());
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.value().data(), bytes.value().size());
  auto header = hfdraco::ReadDracoHeader(buffer);
  if (!header.ok()) return Fail(options.input + ": " + header.status().error_msg_string());

  const auto start = std::chrono::steady_clock::now();
  auto decoded = hfdraco::DecodeGeometry(&buffer, options.threads);
  const auto stop = std::chrono::steady_clock::now();
  if (!decoded.ok()) return Fail(options.input + ": " + decoded.status().error_msg_string());
  const std::unique_ptr<draco::PointCloud> geometry = std::move(decoded).value();
  const double decode_ms = std::chrono::duration<double, std::milli>(stop - start).count();

  const draco::Status written = hfdraco::WriteGeometryFile(*geometry, options.output);
  if (!written.ok()) return Fail(written.error_msg_string());

  const draco::Mesh *mesh = hfdraco::AsMesh(geometry.get());
  std::printf("Input:  %s (%zu bytes): %s, method %s\n", options.input.c_str(),
              bytes.value().size(), mesh ? "mesh" : "point cloud",
              header.value().MethodName().c_str());
  std::printf("Decoded %" PRIu32 " points", geometry->num_points());
  if (mesh) std::printf(", %" PRIu32 " faces", mesh->num_faces());
  std::printf("\nOutput: %s\n", options.output.c_str());
  std::printf("Decode time: %.3f ms\n", decode_ms);
  return 0;
}
