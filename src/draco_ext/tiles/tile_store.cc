#include "draco_ext/tiles/tile_store.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace hfdraco {
namespace {

draco::Status IoError(const std::string &message) {
  return draco::Status(draco::Status::IO_ERROR, message);
}

}  // namespace

draco::StatusOr<TileStore> TileStore::Create(const std::string &directory, size_t nodes,
                                             size_t buffer_bytes) {
  std::error_code ec;
  std::filesystem::remove_all(directory, ec);
  std::filesystem::create_directories(directory, ec);
  if (ec || !std::filesystem::is_directory(directory)) {
    return IoError("cannot create the work folder '" + directory + "': " + ec.message());
  }
  TileStore store;
  store.directory_ = directory;
  store.per_node_ =
      std::max<size_t>(64, buffer_bytes / sizeof(SpillRecord) / std::max<size_t>(nodes, 1));
  store.buffers_.resize(nodes);
  store.counts_.assign(nodes, 0);
  store.written_.assign(nodes, 0);
  return store;
}

TileStore::~TileStore() {}

std::string SpillFilePath(const std::string &directory, size_t node) {
  return directory + "/node_" + std::to_string(node) + ".bin";
}

draco::Status ReadSpillFile(const std::string &path, uint64_t records, size_t max_records,
                            const std::function<void(const SpillRecord *, size_t)> &visit) {
  if (records == 0) return draco::OkStatus();
  FILE *f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return IoError("cannot read the spill file '" + path + "'");
  std::vector<SpillRecord> chunk(
      std::max<size_t>(1, static_cast<size_t>(std::min<uint64_t>(max_records, records))));
  uint64_t left = records;
  while (left > 0) {
    const size_t want = static_cast<size_t>(std::min<uint64_t>(left, chunk.size()));
    const size_t got = std::fread(chunk.data(), sizeof(SpillRecord), want, f);
    if (got != want) {
      std::fclose(f);
      return IoError("the spill file '" + path + "' is shorter than written");
    }
    visit(chunk.data(), got);
    left -= got;
  }
  std::fclose(f);
  return draco::OkStatus();
}

draco::StatusOr<std::vector<SpillRecord>> LoadSpillFile(const std::string &path,
                                                        uint64_t records) {
  std::vector<SpillRecord> all;
  all.reserve(static_cast<size_t>(records));
  DRACO_RETURN_IF_ERROR(
      ReadSpillFile(path, records, 1 << 16,
                    [&all](const SpillRecord *r, size_t n) { all.insert(all.end(), r, r + n); }));
  return all;
}

std::string TileStore::PathOf(size_t node) const { return SpillFilePath(directory_, node); }

draco::Status TileStore::Append(size_t node, const SpillRecord &record) {
  std::vector<SpillRecord> &buffer = buffers_[node];
  if (buffer.capacity() < per_node_) buffer.reserve(per_node_);
  buffer.push_back(record);
  ++counts_[node];
  if (buffer.size() >= per_node_) return FlushNode(node);
  return draco::OkStatus();
}

draco::Status TileStore::FlushNode(size_t node) {
  std::vector<SpillRecord> &buffer = buffers_[node];
  if (buffer.empty()) return draco::OkStatus();
  const std::string path = PathOf(node);
  FILE *f = std::fopen(path.c_str(), written_[node] == 0 ? "wb" : "ab");
  if (f == nullptr) {
    return IoError("cannot write the spill file '" + path + "': " + std::strerror(errno));
  }
  const size_t n = std::fwrite(buffer.data(), sizeof(SpillRecord), buffer.size(), f);
  const int closed = std::fclose(f);
  if (n != buffer.size() || closed != 0) {
    return IoError("cannot write the spill file '" + path + "' (disk full?): " +
                   std::strerror(errno));
  }
  written_[node] += n;
  buffer.clear();
  return draco::OkStatus();
}

draco::Status TileStore::Flush() {
  for (size_t node = 0; node < buffers_.size(); ++node) {
    DRACO_RETURN_IF_ERROR(FlushNode(node));
    std::vector<SpillRecord>().swap(buffers_[node]);
  }
  return draco::OkStatus();
}

draco::Status TileStore::ForEachChunk(
    size_t node, size_t max_records,
    const std::function<void(const SpillRecord *, size_t)> &visit) const {
  return ReadSpillFile(PathOf(node), written_[node], max_records, visit);
}

draco::StatusOr<std::vector<SpillRecord>> TileStore::Load(size_t node) const {
  return LoadSpillFile(PathOf(node), written_[node]);
}

void TileStore::Remove() {
  if (removed_ || directory_.empty()) return;
  std::error_code ec;
  std::filesystem::remove_all(directory_, ec);
  removed_ = true;
}

}  // namespace hfdraco
