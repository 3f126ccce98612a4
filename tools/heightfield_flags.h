// The height-field method's command-line flags, shared by hfdraco_encoder and hfdraco_gltf so
// that both accept the same names, ranges and messages.
#ifndef TOOLS_HEIGHTFIELD_FLAGS_H_
#define TOOLS_HEIGHTFIELD_FLAGS_H_

#include <functional>
#include <string>
#include <vector>

#include "hfdraco/hfdraco.h"

namespace hftools {

// Whole-string number parsing: no trailing characters, no overflow, finite.
bool ParseDouble(const std::string &text, double *value);
bool ParseInt(const std::string &text, int *value);

// What a height-field flag sets: the encoder options, and whether a rate flag (-bpp, -bytes,
// -psnr, -all_bitplanes; they exclude each other) was seen already.
struct HeightFieldFlagTarget {
  hfdraco::HeightFieldEncoderOptions *options;
  bool *rate_given;
};

struct HeightFieldFlag {
  const char *name;
  const char *value_name;  // nullptr for a switch
  const char *help;        // continuation lines are indented for a 24-column flag column
  // Applies the flag (`value` empty for switches); returns "" or an error message.
  std::function<std::string(const std::string &value, HeightFieldFlagTarget target)> apply;
};

// -bpp -bytes -psnr -all_bitplanes -split_angle -merge_angle -max_patches -scale
// -precompensate -zero_padding -levels -color_codec -color_weight -color_bpp -normals
// -threads
const std::vector<HeightFieldFlag> &HeightFieldFlags();

}  // namespace hftools

#endif  // TOOLS_HEIGHTFIELD_FLAGS_H_
