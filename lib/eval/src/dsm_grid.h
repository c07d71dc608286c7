#pragma once

#include <string>
#include <vector>

#include "satstereo/io/raster_warp.h"

namespace satstereo::internal {

// Per cell of `grid` (row-major), whether its centre lies outside the raster's extent (any CRS):
// DsmEvalOptions::crop_to_dsm. Throws Error(kInvalidInput) for a raster without a geotransform or CRS.
std::vector<bool> CellsOutsideRaster(const std::string& raster, const TargetGrid& grid);

}  // namespace satstereo::internal
