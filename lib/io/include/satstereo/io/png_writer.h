#pragma once

#include <string>
#include <vector>

#include "satstereo/core/image.h"

namespace satstereo {

// Writes an 8-bit PNG for people to look at: one band (grey), three (RGB) or four (RGBA) of equal
// size, at zlib's `level` (1 - 9; 1 writes a run's preview 3x as fast as zlib's default 6, for a file
// 9 % larger: benchmarks/README.md, "Writing a run's outputs"). The file appears only when complete;
// Error(kIo) names the file on failure.
void WritePng(const std::string& path, const std::vector<ImageView<const unsigned char>>& bands, int level = 1);

}  // namespace satstereo
