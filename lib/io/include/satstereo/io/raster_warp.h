#pragma once

#include <array>
#include <string>

#include "satstereo/core/image.h"

namespace satstereo {

// A target grid: size, GDAL geotransform and CRS (WKT or "EPSG:n").
struct TargetGrid {
  int width = 0, height = 0;
  std::array<double, 6> geotransform{0, 1, 0, 0, 0, 1};
  std::string crs;
};

// Band 1 of `path` reprojected onto `grid` with GDAL's warper (bilinear by default; "near", "cubic"
// also), as Float32 with NaN where the source has no data or does not reach. Throws Error(kIo) for
// an unreadable file, Error(kInvalidInput) for a raster without georeference or a bad grid.
Image<float> WarpOntoGrid(const std::string& path, const TargetGrid& grid, const std::string& resampling = "bilinear");

// Whether a CRS (WKT or "EPSG:n") is geographic (degrees). Throws Error(kInvalidInput) for a bad CRS.
bool IsGeographicCrs(const std::string& crs);

}  // namespace satstereo
