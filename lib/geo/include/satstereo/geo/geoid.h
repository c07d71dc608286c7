#pragma once

#include <memory>
#include <string>

#include "satstereo/core/non_copyable.h"

namespace satstereo {

// A geoid undulation grid (EGM96 .gtx, or any vertical grid PROJ reads: GTX, GeoTIFF) used through
// PROJ's vgridshift with bilinear interpolation. RPC heights are ellipsoidal; DEMs such as SRTM are
// geoid heights: h_ellipsoid = h_geoid + N(lon, lat). Not thread-safe: use one object per thread.
class GeoidGrid : NonCopyable {
 public:
  // Throws Error(kIo) naming the file when it is missing or PROJ cannot read it.
  explicit GeoidGrid(const std::string& grid_path);
  ~GeoidGrid();

  const std::string& path() const { return path_; }

  // Undulation N in metres at (lon, lat). Throws Error(kNoOverlap) outside the grid.
  double UndulationM(double lon_deg, double lat_deg) const;
  double EllipsoidalToGeoidHeight(double lon_deg, double lat_deg, double h_ellipsoidal_m) const {
    return h_ellipsoidal_m - UndulationM(lon_deg, lat_deg);
  }
  double GeoidToEllipsoidalHeight(double lon_deg, double lat_deg, double h_geoid_m) const {
    return h_geoid_m + UndulationM(lon_deg, lat_deg);
  }

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace satstereo
