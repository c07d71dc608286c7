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
// The table of the codes `used` only: entries up to the largest code used (a GDAL colour table has no
// gaps), the others transparent black. A legend made from it (QGIS lists every entry) holds what the
// raster holds, not 256 codes.
std::vector<std::pair<int, std::array<unsigned char, 4>>> LabelColorTable(const std::array<bool, 256>& used);

}  // namespace satstereo
