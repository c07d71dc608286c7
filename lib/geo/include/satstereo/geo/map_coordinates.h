#pragma once

// Coordinates in a projected CRS (geo/projected_crs.h): easting and northing in metres.

namespace satstereo {

struct MapPoint {
  double easting_m = 0.0;
  double northing_m = 0.0;
};

// A box of eastings and northings in one CRS (min > max: empty).
struct MapBounds {
  double min_e = 0, min_n = 0, max_e = -1, max_n = -1;
  bool empty() const { return min_e > max_e; }
  bool Intersects(const MapBounds& o) const {
    return !empty() && !o.empty() && min_e <= o.max_e && o.min_e <= max_e && min_n <= o.max_n && o.min_n <= max_n;
  }
};

}  // namespace satstereo
