#include "satstereo/rectify/height_range_from_dem.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "satstereo/core/error.h"
#include "satstereo/geo/geoid.h"

namespace satstereo {

DemHeightRange HeightRangeFromDem(const RpcModel& left, const PixelWindow& tile, const DsmSurface& dem,
                                  const GeoidGrid* geoid, double margin_m) {
  if (!(margin_m >= 0)) throw Error(ErrorCategory::kInvalidInput, "DEM height range: the margin must be >= 0");
  DemHeightRange range;
  range.min_h_m = std::numeric_limits<double>::max();
  range.max_h_m = std::numeric_limits<double>::lowest();
  constexpr int kGrid = 16;
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const double x = tile.x + (tile.width - 1) * i / (kGrid - 1.0);
      const double y = tile.y + (tile.height - 1) * j / (kGrid - 1.0);
      double h = left.height_off, lon = 0, lat = 0;
      bool on_dem = false;
      for (int k = 0; k < 8; ++k) {
        left.Localize(x, y, h, &lon, &lat);
        double ground = dem.HeightAt(lon, lat);
        if (!std::isfinite(ground)) break;
        if (geoid != nullptr) ground = geoid->GeoidToEllipsoidalHeight(lon, lat, ground);
        on_dem = true;
        const bool converged = std::abs(ground - h) < 0.5;
        h = ground;
        if (converged) break;
      }
      if (!on_dem) continue;
      range.min_h_m = std::min(range.min_h_m, h);
      range.max_h_m = std::max(range.max_h_m, h);
      ++range.samples;
    }
  }
  if (range.samples == 0) throw Error(ErrorCategory::kNoOverlap, "DEM height range: the tile is not on the DEM");
  range.min_h_m -= margin_m;
  range.max_h_m += margin_m;
  return range;
}

}  // namespace satstereo
