#pragma once

// The colours satstereo gives the US3D / LAS label codes in label rasters and previews: ground brown,
// high vegetation green, building red, water blue, bridge yellow, unlabeled grey, no data (0) black.
// Any other code gets a stable colour of its own.

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace satstereo {

std::array<unsigned char, 3> LabelColor(std::uint8_t code);
// index -> (r, g, b, a) for all 256 codes, as GeoTiffOptions::color_table wants it.
std::vector<std::pair<int, std::array<unsigned char, 4>>> LabelColorTable();

}  // namespace satstereo
