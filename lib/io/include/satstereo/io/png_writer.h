#pragma once

#include <string>
#include <vector>

#include "satstereo/core/image.h"

namespace satstereo {

// Writes an 8-bit PNG for people to look at: one band (grey), three (RGB) or four (RGBA) of equal
// size. The file appears only when complete; Error(kIo) names the file on failure.
void WritePng(const std::string& path, const std::vector<ImageView<const unsigned char>>& bands);

}  // namespace satstereo
