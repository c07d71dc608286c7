#pragma once

#include <memory>
#include <string>

#include "satstereo/core/image.h"
#include "satstereo/rectify/rectification.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// A DSM raster (ellipsoidal heights, any projected or geographic CRS GDAL and PROJ know) read whole,
// sampled bilinearly at (lon, lat). NaN cells are holes.
class DsmSurface {
 public:
  // Throws Error(kIo) when the file cannot be read, Error(kInvalidInput) without a geotransform or CRS.
  explicit DsmSurface(const std::string& path);
  ~DsmSurface();
  DsmSurface(const DsmSurface&) = delete;
  DsmSurface& operator=(const DsmSurface&) = delete;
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
DemHeightRange HeightRangeFromDem(const RpcModel& left, const TileWindow& tile, const DsmSurface& dem,
                                  const GeoidGrid* geoid, double margin_m);

// The ground-truth disparity of a rectified pair, as US3D builds it: every left rectified pixel's
// 3-D point is the first intersection of its left ray (localized through the left RPC, heights from
// above) with the DSM; projected through the right RPC into the right rectified crop, the horizontal
// difference is the disparity u_left - u_right and the vertical one v_right - v_left the residual
// parallax. NaN where the ray misses the DSM.
struct GroundTruthDisparity {
  Image<float> disparity;
  Image<float> vertical;
};
GroundTruthDisparity DisparityFromDsm(const Rectification& rect, const RpcModel& left, const RpcModel& right,
                                      const DsmSurface& dsm, double step_m = 0.25);

}  // namespace satstereo
