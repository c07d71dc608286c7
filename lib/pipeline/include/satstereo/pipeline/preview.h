#pragma once

// preview.png: the hillshaded DSM beside the label map (when there are labels), at most 800 px per
// panel, with a scale bar and the colour legend of the labels present.

#include <string>

#include "satstereo/mvs/fusion.h"

namespace satstereo {

// Throws Error(kIo) naming the file.
void WritePreview(const std::string& path, const FusionGrid& grid, const FusedRasters& rasters, bool labels);

}  // namespace satstereo
