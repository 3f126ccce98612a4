// Identifiers that hfdraco writes into Draco containers (documented in docs/bitstream.md).
#ifndef DRACO_EXT_METHOD_IDS_H_
#define DRACO_EXT_METHOD_IDS_H_

#include <cstdint>

namespace hfdraco {

// Value of the Draco header's encoder-method byte for the height-field point-cloud method.
// Stock Draco uses 0 (sequential) and 1 (kd-tree / edgebreaker); a high value leaves room
// for methods Draco may add, and stock decoders reject it with "Unsupported encoding method."
constexpr uint8_t kHeightFieldEncodingMethod = 0xC8;

// Attributes-decoder type byte of the height-field position coder, and of Draco's stock
// sequential attribute coders used for the other attributes in our container.
constexpr uint8_t kHeightFieldAttributesDecoderType = 0xC8;
constexpr uint8_t kSequentialAttributesDecoderType = 0x00;
// The height-field colour coder (docs/bitstream.md section 4): the COLOR attribute, as 8-bit
// R'G'B', coded on the patch grids.
constexpr uint8_t kHeightFieldColourDecoderType = 0xC9;
// Normals derived from the decoded height fields (docs/bitstream.md section 3.6): the NORMAL
// attribute, DT_FLOAT32 x 3, at zero bytes.
constexpr uint8_t kDerivedNormalsDecoderType = 0xCA;

}  // namespace hfdraco

#endif  // DRACO_EXT_METHOD_IDS_H_
