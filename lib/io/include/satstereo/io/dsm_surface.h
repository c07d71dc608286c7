#pragma once

#include <memory>
#include <string>

#include "satstereo/core/non_copyable.h"

namespace satstereo {

// A DSM raster (ellipsoidal heights, any projected or geographic CRS GDAL and PROJ know) read whole,
// sampled bilinearly at (lon, lat). NaN cells are holes.
class DsmSurface : NonCopyable {
 public:
  // Throws Error(kIo) when the file cannot be read, Error(kInvalidInput) without a geotransform or CRS.
  explicit DsmSurface(const std::string& path);
  ~DsmSurface();
  // NaN outside the raster or in a hole. Thread-safe.
  double HeightAt(double lon_deg, double lat_deg) const;
  // The same in two steps, for many samples along one line: (lon, lat) to the DSM's CRS, then the
  // height at a point of that CRS.
  void ToDsmCrs(double lon_deg, double lat_deg, double* x, double* y) const;
  double HeightAtCrs(double x, double y) const;
  float min_h() const { return min_h_; }
  float max_h() const { return max_h_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  float min_h_ = 0, max_h_ = 0;
};

}  // namespace satstereo
