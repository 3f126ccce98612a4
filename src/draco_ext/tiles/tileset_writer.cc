#include "draco_ext/tiles/tileset_writer.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

namespace hfdraco {
namespace {

using Json = nlohmann::ordered_json;

// Boxes of flat tiles still need a positive thickness for some viewers' culling.
constexpr double kMinHalfSize = 1e-6;

Json TileJson(const TilesetDescription &tileset, int index, int depth) {
  const TilesetTile &tile = tileset.tiles[index];
  Json json = Json::object();
  if (index == 0) {
    const std::array<double, 3> &o = tileset.origin;
    json["transform"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, o[0], o[1], o[2], 1};
  }
  Json box = Json::array();
  for (int c = 0; c < 3; ++c) box.push_back(0.5 * (tile.min[c] + tile.max[c]));
  for (int axis = 0; axis < 3; ++axis) {
    for (int c = 0; c < 3; ++c) {
      box.push_back(c == axis ? std::max(kMinHalfSize, 0.5 * (tile.max[c] - tile.min[c])) : 0.0);
    }
  }
  json["boundingVolume"] = {{"box", box}};
  json["geometricError"] = tile.geometric_error;
  json["refine"] = "REPLACE";
  if (!tile.content_uri.empty()) json["content"] = {{"uri", tile.content_uri}};
  if (!tile.children.empty() && depth < 64) {
    Json children = Json::array();
    for (int child : tile.children) children.push_back(TileJson(tileset, child, depth + 1));
    json["children"] = std::move(children);
  }
  return json;
}

}  // namespace

std::string TilesetJson(const TilesetDescription &tileset) {
  Json json = Json::object();
  json["asset"] = {{"version", "1.1"}, {"generator", tileset.generator}};
  const double root_error = tileset.tiles.empty() ? 0 : tileset.tiles[0].geometric_error;
  // Error of showing nothing at all: larger than the root's.
  json["geometricError"] = root_error * 2;
  if (!tileset.tiles.empty()) json["root"] = TileJson(tileset, 0, 0);
  return json.dump(1) + "\n";
}

draco::Status WriteTilesetAtomically(const TilesetDescription &tileset, const std::string &path) {
  const std::string text = TilesetJson(tileset);
  const std::string temporary = path + ".tmp";
  FILE *f = std::fopen(temporary.c_str(), "wb");
  if (f == nullptr) {
    return draco::Status(draco::Status::IO_ERROR,
                         "cannot write '" + temporary + "': " + std::strerror(errno));
  }
  const size_t written = std::fwrite(text.data(), 1, text.size(), f);
  const bool flushed = std::fflush(f) == 0;
  const bool closed = std::fclose(f) == 0;
  if (written != text.size() || !flushed || !closed) {
    std::remove(temporary.c_str());
    return draco::Status(draco::Status::IO_ERROR,
                         "cannot write '" + temporary + "' (disk full?): " + std::strerror(errno));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    return draco::Status(draco::Status::IO_ERROR,
                         "cannot rename '" + temporary + "' to '" + path + "': " +
                             std::strerror(errno));
  }
  return draco::OkStatus();
}

}  // namespace hfdraco
