// Attributes decoder of the height-field method for the POSITION attribute: decodes the
// position section into the heights of the patches parsed by the point-cloud decoder and
// writes the reconstructed points into the POSITION attribute (float32 x 3).
#ifndef DRACO_EXT_HEIGHTFIELD_ATTRIBUTES_DECODER_H_
#define DRACO_EXT_HEIGHTFIELD_ATTRIBUTES_DECODER_H_

#include "draco/compression/attributes/attributes_decoder.h"

namespace hfdraco {

class HeightFieldPointCloudDecoder;

class HeightFieldAttributesDecoder : public draco::AttributesDecoder {
 public:
  explicit HeightFieldAttributesDecoder(HeightFieldPointCloudDecoder *owner) : owner_(owner) {}

 protected:
  bool DecodePortableAttributes(draco::DecoderBuffer *in_buffer) override;

 private:
  HeightFieldPointCloudDecoder *owner_;
};

// The COLOR attribute (DT_UINT8, 3 components) from the colour section (hf::DecodeColourSection),
// which follows the position section.
class HeightFieldColourAttributesDecoder : public draco::AttributesDecoder {
 public:
  explicit HeightFieldColourAttributesDecoder(HeightFieldPointCloudDecoder *owner)
      : owner_(owner) {}

 protected:
  bool DecodePortableAttributes(draco::DecoderBuffer *in_buffer) override;

 private:
  HeightFieldPointCloudDecoder *owner_;
};

// The NORMAL attribute (DT_FLOAT32, 3 components) derived from the decoded height fields
// (hf::DeriveNormals); it reads no bytes. It must follow the position decoder.
class DerivedNormalsAttributesDecoder : public draco::AttributesDecoder {
 public:
  explicit DerivedNormalsAttributesDecoder(HeightFieldPointCloudDecoder *owner) : owner_(owner) {}

 protected:
  bool DecodePortableAttributes(draco::DecoderBuffer *in_buffer) override;

 private:
  HeightFieldPointCloudDecoder *owner_;
};

}  // namespace hfdraco

#endif  // DRACO_EXT_HEIGHTFIELD_ATTRIBUTES_DECODER_H_
