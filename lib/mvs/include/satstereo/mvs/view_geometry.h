#pragma once

// What pair selection knows about one image: its RPC, its size, its date and its sun, and the viewing
// geometry that the RPC gives at a ground point.

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/core/calendar.h"
#include "satstereo/geo/geodetic.h"
#include "satstereo/rpc/rpc_from_camera.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

struct ViewInfo {
  std::string name;  // for tables and messages: the file name
  RpcModel rpc;
  int width = 0, height = 0;
  // Acquisition time, UTC days since 1970-01-01 (fractional); absent when the metadata has none.
  std::optional<double> time_days;
  // Sun angles from the metadata, degrees; NaN when unknown.
  double sun_azimuth_deg = std::numeric_limits<double>::quiet_NaN();
  double sun_elevation_deg = std::numeric_limits<double>::quiet_NaN();
};

// The viewing geometry of a view at a ground point, from its RPC alone.
struct ViewingGeometry {
  ImagePoint pixel;                  // where the point projects
  Eigen::Vector3d to_satellite;      // unit vector from the ground point towards the satellite, local ENU
  Eigen::Vector2d along_track;       // unit horizontal direction (E, N) of increasing image rows on the ground
  double incidence_deg = 0;          // angle between `to_satellite` and the vertical (off-nadir on the ground)
  double satellite_azimuth_deg = 0;  // azimuth of the satellite seen from the point, clockwise from north
};

// Localizes the point's pixel at h - 50 m and h + 50 m (the RPC's line of sight) and one row further.
// Throws Error(kNumericalFailure) when localization fails and Error(kDegenerateGeometry) when the line
// of sight is horizontal or not finite.
ViewingGeometry ViewingGeometryAt(const RpcModel& rpc, const GeodeticPoint& ground);

// Which points of a 17 x 17 grid over a ground volume's horizontal box, at its mid height, project
// inside an image of the given size (pixel centres from 0 to size - 1, RPC00B convention); row-major.
// The share of true values is the image's coverage of the AOI.
inline constexpr int kFootprintGrid = 17;
std::vector<bool> FootprintMask(const RpcModel& rpc, int width, int height, const GroundVolume& aoi);

// The lon/lat box every image sees at height h (the intersection of the boxes of their corners
// localized at h), with the height range [min_h, max_h]. Throws Error(kNoOverlap) naming the images
// when the boxes do not intersect, Error(kInvalidInput) without views.
GroundVolume CommonFootprint(const std::vector<ViewInfo>& views, double h, double min_h, double max_h);

// The lon/lat box of the ground that at least two images see: the bounding box of the pairwise
// intersections (for a reference view between two side views, all of the reference). Throws
// Error(kNoOverlap) when no two images overlap.
GroundVolume StereoFootprint(const std::vector<ViewInfo>& views, double h, double min_h, double max_h);

}  // namespace satstereo
