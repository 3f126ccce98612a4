// hfdraco_fuzz_seeds OUT_DIR FILE.drc...: splits encoder outputs into seed inputs for the fuzz
// targets (layouts in fuzz/README.md): OUT_DIR/decode gets every file; for height-field files
// without other attributes, OUT_DIR/headers gets their headers, OUT_DIR/mask the first masks
// and OUT_DIR/tarp a few patches re-coded as one interleaved stream (complete and cut).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "draco/core/decoder_buffer.h"
#include "draco/core/varint_decoding.h"
#include "draco_ext/method_ids.h"
#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/syntax.h"
#include "hfcore/coding/tarp_interleave.h"
#include "hfcore/coding/point_layer_decoder.h"
#include "hfcore/decoder.h"

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

bool Write(const fs::path &path, const Bytes &bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char *>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(out);
}

void PutU16(Bytes *b, uint32_t v) {
  b->push_back(static_cast<uint8_t>(v & 0xff));
  b->push_back(static_cast<uint8_t>(v >> 8));
}

// Offset of the position section in a height-field file whose only attribute decoder is the
// height-field one (0 if it has others: their Draco data would come first).
size_t PositionSectionOffset(const Bytes &file, size_t geometry_end) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char *>(file.data()) + geometry_end, file.size() - geometry_end);
  uint8_t decoders = 0, type = 0;
  if (!buffer.Decode(&decoders) || decoders != 1 || !buffer.Decode(&type) ||
      type != hfdraco::kHeightFieldAttributesDecoderType)
    return 0;
  uint32_t attributes = 0;
  if (!draco::DecodeVarint(&attributes, &buffer) || attributes != 1) return 0;
  uint8_t descriptor[4];
  uint32_t unique_id = 0;
  if (!buffer.Decode(descriptor, 4) || !draco::DecodeVarint(&unique_id, &buffer)) return 0;
  return geometry_end + static_cast<size_t>(buffer.decoded_size());
}

int SplitFile(const fs::path &out, const fs::path &path) {
  std::ifstream in(path, std::ios::binary);
  const Bytes file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string stem = path.stem().string();
  if (!Write(out / "decode" / stem, file)) return 1;
  constexpr size_t kHeader = 11;  // Draco header; our encoder writes no metadata
  if (file.size() <= kHeader || file[8] != hfdraco::kHeightFieldEncodingMethod ||
      (file[9] | (file[10] << 8)) != 0)
    return 0;
  size_t consumed = 0;
  auto geometry_or = hf::ParseGeometrySection(file.data() + kHeader, file.size() - kHeader, &consumed);
  if (!geometry_or.ok()) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), geometry_or.status().message().c_str());
    return 1;
  }
  hf::GeometrySection &g = geometry_or.value();
  const size_t geometry_header = consumed - g.mask_bytes;
  const uint8_t *masks = file.data() + kHeader + geometry_header;

  // mask: the first patches that fit the target's grid limits.
  Bytes mask_seed(1, 0);
  size_t cells = 0;
  int count = 0;
  for (const hf::PatchHeader &h : g.headers) {
    if (count == 4 || h.width > 1024 || h.height > 1024 ||
        cells + static_cast<size_t>(h.width) * h.height > (size_t{1} << 16))
      break;
    PutU16(&mask_seed, h.width - 1);
    PutU16(&mask_seed, h.height - 1);
    cells += static_cast<size_t>(h.width) * h.height;
    ++count;
  }
  if (count > 0) {
    mask_seed[0] = static_cast<uint8_t>(count - 1);
    mask_seed.insert(mask_seed.end(), masks, masks + g.mask_bytes);
    if (!Write(out / "mask" / stem, mask_seed)) return 1;
  }

  // The point layer (syntax 4) follows the masks.
  size_t layer_bytes = 0;
  const size_t layer_at = kHeader + consumed;
  if (!hf::DecodePointLayer(g.stream, file.data() + layer_at, file.size() - layer_at, &layer_bytes)
           .ok())
    return 1;
  const size_t position = PositionSectionOffset(file, layer_at + layer_bytes);
  if (position == 0) return 0;
  hf::BitReader reader(file.data() + position, file.size() - position);
  hf::PositionHeader ph;
  if (!hf::ParsePositionHeader(g.stream, g.stream.num_patches, &reader, &ph).ok()) return 1;
  const size_t position_header = reader.bytes_consumed();

  // headers: geometry header and position header, back to back.
  Bytes headers(file.begin() + kHeader, file.begin() + kHeader + geometry_header);
  headers.insert(headers.end(), file.begin() + position, file.begin() + position + position_header);
  if (!Write(out / "headers" / stem, headers)) return 1;

  // tarp: decode the file's coefficients, re-code up to four small patches on their own.
  const size_t n = g.headers.size();
  std::vector<const hf::WaveletLayout *> layouts(n);
  std::vector<hf::TarpPlan> plans(n);
  for (size_t i = 0; i < n; ++i) {
    layouts[i] = &g.layouts[i];
    plans[i] = {ph.patches[i].max_exponent, static_cast<int>(ph.patches[i].passes)};
  }
  const uint8_t *stream = file.data() + position + position_header;
  const size_t present = file.size() - position - position_header;
  auto decoded = hf::DecodeInterleavedTarp(layouts, plans, g.stream.height_min_exponent, stream,
                                           present, ph.stream_bytes, UINT64_MAX);
  if (!decoded.ok()) return 1;
  const int e_min = g.stream.height_min_exponent;
  if (e_min < -100 || e_min > 100) return 0;
  std::vector<size_t> chosen;
  for (size_t i = 0; i < n && chosen.size() < 4; ++i) {
    // The tarp target takes one level count for all its patches: the stream's.
    if (g.headers[i].width <= 256 && g.headers[i].height <= 256 && plans[i].passes > 0 &&
        hf::PatchWaveletLevels(g.stream, g.headers[i]) == g.stream.wavelet_levels)
      chosen.push_back(i);
  }
  if (chosen.empty()) return 0;
  std::vector<const hf::WaveletLayout *> sub_layouts;
  std::vector<const std::vector<double> *> sub_coefficients;
  std::vector<hf::TarpPlan> sub_plans;
  Bytes tarp(3, 0);
  tarp[0] = static_cast<uint8_t>((chosen.size() - 1) | (static_cast<int>(g.stream.wavelet) << 2) |
                                 (g.stream.wavelet_levels << 3));
  tarp[1] = static_cast<uint8_t>(static_cast<int8_t>(e_min));
  for (size_t i : chosen) {
    sub_layouts.push_back(layouts[i]);
    sub_coefficients.push_back(&decoded.value().coefficients[i]);
    sub_plans.push_back(plans[i]);
    tarp.push_back(static_cast<uint8_t>(g.headers[i].width - 1));
    tarp.push_back(static_cast<uint8_t>(g.headers[i].height - 1));
    tarp.push_back(static_cast<uint8_t>(plans[i].max_exponent - e_min));
    tarp.push_back(static_cast<uint8_t>(plans[i].passes));
    const std::vector<uint8_t> &mask = g.patches.patches[i].mask;
    Bytes bits((mask.size() + 7) / 8, 0);
    for (size_t c = 0; c < mask.size(); ++c)
      if (mask[c]) bits[c / 8] |= static_cast<uint8_t>(0x80 >> (c % 8));
    tarp.insert(tarp.end(), bits.begin(), bits.end());
  }
  auto recoded = hf::EncodeInterleavedTarp(sub_layouts, sub_coefficients, sub_plans, e_min);
  if (!recoded.ok()) return 1;
  Bytes complete = tarp;
  complete.insert(complete.end(), recoded.value().begin(), recoded.value().end());
  if (!Write(out / "tarp" / stem, complete)) return 1;
  if (recoded.value().size() > 8) {  // the same, cut: 16 bytes declared but missing
    Bytes cut = tarp;
    cut[2] = 16;
    cut.insert(cut.end(), recoded.value().begin(), recoded.value().end() - 8);
    if (!Write(out / "tarp" / (stem + "-cut"), cut)) return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 3) {
    std::fprintf(stderr, "Usage: hfdraco_fuzz_seeds OUT_DIR FILE.drc...\n");
    return 2;
  }
  int failures = 0;
  for (int i = 2; i < argc; ++i) failures += SplitFile(argv[1], argv[i]);
  return failures == 0 ? 0 : 1;
}
