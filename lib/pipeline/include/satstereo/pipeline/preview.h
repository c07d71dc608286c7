#pragma once

// preview.png: the hillshaded DSM, its colour relief (the 2nd to 98th percentile of the heights) and
// the label map (when there are labels), at most 800 px per panel, with a scale bar, the relief's
// height legend and the colour legend of the labels present.

#include <string>

#include "satstereo/mvs/fusion.h"

namespace satstereo {

// The cells a preview reads, gathered tile by tile: every step-th cell of the grid (step: grid
// cells per preview pixel) and its last row and column, so the grid never sits in memory whole.
struct PreviewSamples {
  explicit PreviewSamples(const FusionGrid& grid);
  void Take(const FusedRasters& tile);  // copies the tile's sampled cells
  int step = 1, grid_width = 0, grid_height = 0;
  // Sample (i, j) is cell (min(i step, width - 1), min(j step, height - 1)).
  Image<float> dsm;
  Image<std::uint8_t> labels;
  // 1 where a cell of the pixel's step x step block changed between the dates (FusedRasters::change).
  Image<std::uint8_t> changed;
};

// Throws Error(kIo) naming the file.
void WritePreview(const std::string& path, const FusionGrid& grid, const PreviewSamples& samples, bool labels);
void WritePreview(const std::string& path, const FusionGrid& grid, const FusedRasters& rasters, bool labels);

}  // namespace satstereo
