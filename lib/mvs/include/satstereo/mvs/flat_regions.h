#pragma once

// Flat regions: water is level, and stereo cannot see it. Its texture (waves, glint) changes between
// the dates and the views, so a pair matches it at random or drags in the disparity of its banks,
// and its cells scatter metres around the surface. Each connected region of fused cells whose label
// is listed (US3D / LAS 9, water) takes one height, the median of its cells' heights: most of a
// river's cells are wrong, but not the same way. The 12-view synthetic city: water within 1 m 18 -> 41 %.

#include <cstdint>
#include <string>
#include <vector>

#include "satstereo/mvs/fusion.h"

namespace satstereo {

struct FlatRegionOptions {
  std::vector<std::uint8_t> labels;  // empty: off
  // Regions of fewer cells keep their heights (a pond of a few cells: its median is its cells').
  int min_cells = 400;
  bool Check(std::string* why) const;
};

struct FlatRegionSummary {
  int regions = 0;             // regions flattened
  std::int64_t cells = 0;      // cells they hold
  std::vector<float> heights;  // each region's height, in the order of their first cell (row major)
};

// Sets the height of every cell of each connected region (8-neighbours) of the listed labels with at
// least min_cells cells to the region's median height; labels, counts and the rest stay. Throws
// Error(kInvalidInput) for bad options.
FlatRegionSummary FlattenRegions(const FlatRegionOptions& options, FusedRasters* rasters);

}  // namespace satstereo
