// hfdraco_tiles: a point cloud (PLY or LAS, any size) into a 3D Tiles 1.1 tileset of
// height-field-coded glTF point clouds, streamed within a memory budget (docs/tiles.md).
//   hfdraco_tiles IN OUT_DIR [-bpp X] [-memory_mb N] [-tile_points N] [-margin D]
//                 [-scale S|auto] [-seams own|overlap] [-threads N] [-write_union OUT.ply] [-quiet]
//   hfdraco_tiles -phase split IN OUT_DIR [flags]   (then -phase encode OUT_DIR -node N for
//   every node, then -phase write OUT_DIR; -phase abort OUT_DIR cleans up a failed run)
#include <cmath>
#include <cstdio>
#include <string>

#include "draco_ext/geometry_io.h"
#include "draco_ext/tiles/tiler.h"
#include "heightfield_flags.h"
#include "hfcore/heap.h"

namespace {

void PrintUsage(FILE *to) {
  std::fprintf(
      to,
      "Usage: hfdraco_tiles IN OUT_DIR [flags]\n"
      "  IN          point cloud: PLY (binary little-endian or ascii; x/y/z float or double,\n"
      "              optional red/green/blue) or uncompressed LAS 1.0-1.4 (positions, RGB),\n"
      "              read in chunks: never held in memory whole\n"
      "  OUT_DIR     gets tileset.json (3D Tiles 1.1, refine REPLACE) and tiles/<node>.glb\n"
      "              (HFDRACO_point_cloud_compression); tileset.json is written last, and only\n"
      "              if every tile succeeded\n"
      "Flags:\n"
      "  -bpp X            bits per input point of every tile (height-field method, the\n"
      "                    tile's whole .glb counted), default 2\n"
      "  -scale S|auto     height-field grid density (resampled points per input point),\n"
      "                    default auto: searched for the rate (slower, as in hfdraco_encoder)\n"
      "  -memory_mb N      memory budget in MiB, default 2048. 32 MiB + 1/8 of it is kept for\n"
      "                    buffers and the grid histogram; the rest is shared by the -threads\n"
      "                    concurrent tile encodes at about %d bytes per point (x %.2f for\n"
      "                    margin points), which caps -tile_points: at the default budget and\n"
      "                    1 thread, %llu points\n"
      "  -tile_points N    most points of a leaf tile, default %llu (or the budget's cap if\n"
      "                    smaller); internal tiles keep a subsample of N/4 points\n"
      "  -margin D         neighbour margin around each leaf (input units), default 3 x the\n"
      "                    mean point spacing estimated from the grid counts\n"
      "  -seams overlap|own  overlap (default): each leaf also codes the neighbours' points\n"
      "                    within the margin, so seams are as good as inside one file (tiles\n"
      "                    overlap by the margin); own: each leaf codes its own points only\n"
      "  -threads N        concurrent tile encodes, default 1; the output bytes do not depend\n"
      "                    on it\n"
      "  -write_union P    after tiling, decode every leaf and write their union to P (.ply),\n"
      "                    in the input's re-centred frame (for hfdraco_metrics IN P)\n"
      "  -quiet            no progress lines\n"
      "  -help             this text\n"
      "Phases (what python3 -m hfdraco.tiles runs on Dask; OUT_DIR shared by all):\n"
      "  hfdraco_tiles -phase split IN OUT_DIR [flags]  passes 1-3: spill files and plan\n"
      "              in OUT_DIR/.work; prints the number of nodes (encode jobs)\n"
      "  hfdraco_tiles -phase encode OUT_DIR -node N   one node's tile (any order, may be\n"
      "              repeated: the same bytes)\n"
      "  hfdraco_tiles -phase write OUT_DIR            tileset.json, removes .work\n"
      "  hfdraco_tiles -phase abort OUT_DIR            removes .work, tiles, tileset.json\n"
      "  The three phases give the same bytes as one run with the same flags.\n",
      static_cast<int>(hfdraco::kEncoderBytesPerPoint), 1.25,
      static_cast<unsigned long long>(hfdraco::MaxTilePoints(2048, 1)),
      static_cast<unsigned long long>(hfdraco::kDefaultTilePoints));
}

int Fail(const std::string &message) {
  std::fprintf(stderr, "hfdraco_tiles: %s\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char **argv) {
  hf::UseOneHeapArena();  // hfcore/heap.h
  hfdraco::TilerOptions options;
  std::string union_path;
  bool quiet = false;
  std::string phase;
  int node = -1;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-help" || arg == "-h" || arg == "--help") {
      PrintUsage(stdout);
      return 0;
    }
    if (arg == "-quiet") {
      quiet = true;
      continue;
    }
    if (arg.size() > 1 && arg[0] == '-') {
      if (i + 1 >= argc) return Fail("flag " + arg + " needs a value (see -help)");
      const std::string value = argv[++i];
      double number = 0;
      int integer = 0;
      if (arg == "-bpp") {
        if (!hftools::ParseDouble(value, &number) || !(number > 0)) {
          return Fail("-bpp must be a positive number, got '" + value + "'");
        }
        options.bits_per_point = number;
      } else if (arg == "-memory_mb") {
        if (!hftools::ParseInt(value, &integer) || integer < 1) {
          return Fail("-memory_mb must be a positive integer, got '" + value + "'");
        }
        options.memory_mb = integer;
      } else if (arg == "-tile_points") {
        if (!hftools::ParseDouble(value, &number) || number < 16 || number > 1e12 ||
            number != std::floor(number)) {
          return Fail("-tile_points must be an integer of at least 16, got '" + value + "'");
        }
        options.tile_points = static_cast<uint64_t>(number);
      } else if (arg == "-margin") {
        if (!hftools::ParseDouble(value, &number) || number < 0) {
          return Fail("-margin must be a number >= 0, got '" + value + "'");
        }
        options.margin = number;
      } else if (arg == "-seams") {
        if (value == "own") {
          options.seams = hfdraco::SeamMode::kOwn;
        } else if (value == "overlap") {
          options.seams = hfdraco::SeamMode::kOverlap;
        } else {
          return Fail("-seams must be overlap or own, got '" + value + "'");
        }
      } else if (arg == "-threads") {
        if (!hftools::ParseInt(value, &integer) || integer < 1 || integer > 256) {
          return Fail("-threads must be an integer from 1 to 256, got '" + value + "'");
        }
        options.threads = integer;
      } else if (arg == "-scale") {
        if (value == "auto") {
          options.sampling_scale = 0;
        } else if (!hftools::ParseDouble(value, &number) || !(number > 0)) {
          return Fail("-scale must be a positive number or auto, got '" + value + "'");
        } else {
          options.sampling_scale = number;
        }
      } else if (arg == "-write_union") {
        union_path = value;
      } else if (arg == "-phase") {
        if (value != "split" && value != "encode" && value != "write" && value != "abort") {
          return Fail("-phase must be split, encode, write or abort, got '" + value + "'");
        }
        phase = value;
      } else if (arg == "-node") {
        if (!hftools::ParseInt(value, &integer) || integer < 0) {
          return Fail("-node must be an integer >= 0, got '" + value + "'");
        }
        node = integer;
      } else {
        return Fail("unknown flag " + arg + " (see -help)");
      }
      continue;
    }
    positional.push_back(arg);
  }
  if (node >= 0 && phase != "encode") return Fail("-node is for -phase encode only");
  if (phase == "encode" || phase == "write" || phase == "abort") {
    if (positional.size() != 1) {
      return Fail("-phase " + phase + " takes the output folder only (see -help)");
    }
    const std::string &out_dir = positional[0];
    if (phase == "abort") {
      hfdraco::AbandonTilerRun(out_dir);
      return 0;
    }
    if (phase == "encode") {
      if (node < 0) return Fail("-phase encode needs -node N");
      auto tile = hfdraco::RunTilerEncode(out_dir, node);
      if (!tile.ok()) return Fail(tile.status().error_msg_string());
      const hfdraco::TileReport &t = tile.value();
      if (!quiet) {
        std::fprintf(stderr, "node %d level %d %s, %llu points -> %llu bytes, error %g%s\n", node,
                     t.level, t.leaf ? "leaf" : "internal",
                     static_cast<unsigned long long>(t.input_points),
                     static_cast<unsigned long long>(t.glb_bytes), t.measured_error,
                     t.kd_tree ? " (kd-tree: too few points for a height field)" : "");
      }
      return 0;
    }
    auto written = hfdraco::RunTilerWrite(out_dir);
    if (!written.ok()) return Fail(written.status().error_msg_string());
    const hfdraco::TilerReport &report = written.value();
    std::printf(
        "%llu points -> %zu tiles (%zu leaves, %d levels) in %s/tileset.json\n"
        "bytes: %llu (leaves %llu), %.4f bits per input point (leaves %.4f)\n"
        "origin (root transform): %.17g %.17g %.17g\n",
        static_cast<unsigned long long>(report.points), report.tiles.size(), report.leaves,
        report.depth, out_dir.c_str(), static_cast<unsigned long long>(report.total_glb_bytes),
        static_cast<unsigned long long>(report.leaf_glb_bytes),
        8.0 * report.total_glb_bytes / report.points, 8.0 * report.leaf_glb_bytes / report.points,
        report.origin[0], report.origin[1], report.origin[2]);
    return 0;
  }
  if (positional.size() != 2) {
    PrintUsage(stderr);
    return Fail(positional.empty() ? "missing input file and output folder"
                                   : positional.size() == 1 ? "missing output folder"
                                                            : "too many arguments");
  }
  options.input = positional[0];
  options.output_dir = positional[1];
  if (!quiet) {
    options.log = [](const std::string &line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  }
  if (phase == "split") {
    if (!union_path.empty()) return Fail("-write_union is for a whole run, not -phase split");
    auto split = hfdraco::RunTilerSplit(options);
    if (!split.ok()) return Fail(split.status().error_msg_string());
    auto nodes = hfdraco::TilerPlanNodes(options.output_dir);
    if (!nodes.ok()) return Fail(nodes.status().error_msg_string());
    std::printf("nodes: %d\n", nodes.value());
    return 0;
  }
  auto result = hfdraco::RunTiler(options);
  if (!result.ok()) return Fail(result.status().error_msg_string());
  const hfdraco::TilerReport &report = result.value();
  const double seconds = report.seconds_total;
  std::printf(
      "%llu points -> %zu tiles (%zu leaves, %d levels) in %s/tileset.json\n"
      "bytes: %llu (leaves %llu), %.4f bits per input point (leaves %.4f)\n"
      "time: %.2f s (read+split %.2f s, encode %.2f s), %.0f points/s\n"
      "origin (root transform): %.17g %.17g %.17g\n",
      static_cast<unsigned long long>(report.points), report.tiles.size(), report.leaves,
      report.depth, options.output_dir.c_str(),
      static_cast<unsigned long long>(report.total_glb_bytes),
      static_cast<unsigned long long>(report.leaf_glb_bytes),
      8.0 * report.total_glb_bytes / report.points, 8.0 * report.leaf_glb_bytes / report.points,
      seconds, report.seconds_read, report.seconds_encode, report.points / seconds,
      report.origin[0], report.origin[1], report.origin[2]);
  if (!union_path.empty()) {
    auto leaves = hfdraco::DecodeTilesetLeaves(options.output_dir + "/tileset.json");
    if (!leaves.ok()) return Fail(leaves.status().error_msg_string());
    const draco::Status written = hfdraco::WriteGeometryFile(*leaves.value(), union_path);
    if (!written.ok()) return Fail(written.error_msg_string());
    std::printf("union of the leaves: %u points -> %s\n", leaves.value()->num_points(),
                union_path.c_str());
  }
  return 0;
}
