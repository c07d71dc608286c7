#pragma once

#include "satstereo/core/pixel_window.h"
#include "satstereo/io/dsm_surface.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// The height range of a tile from a DEM (SRTM, a DSM, ...): a 16 x 16 grid of the tile's pixels, each
// localized on the DEM by fixed-point iterations (h <- DEM(localize(pixel, h)), from the RPC's
// height offset), the DEM heights converted to ellipsoidal ones with `geoid` when given (SRTM is
// above EGM96), then widened by margin_m (what the DEM misses: buildings, trees, its own error).
// Throws Error(kNoOverlap) when no sample falls on the DEM.
class GeoidGrid;
struct DemHeightRange {
  double min_h_m = 0, max_h_m = 0;
  int samples = 0;
};
DemHeightRange HeightRangeFromDem(const RpcModel& left, const PixelWindow& tile, const DsmSurface& dem,
                                  const GeoidGrid* geoid, double margin_m);

}  // namespace satstereo
