#include "satstereo/mvs/view_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "satstereo/core/error.h"
#include "satstereo/geo/local_enu_frame.h"

namespace satstereo {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}  // namespace

ViewingGeometry ViewingGeometryAt(const RpcModel& rpc, const GeodeticPoint& ground) {
  constexpr double kHalfSpan = 50;  // metres along the line of sight: far above the RPC's noise
  ViewingGeometry g;
  g.pixel = rpc.Project(ground.lon_deg, ground.lat_deg, ground.h_m);
  const LocalEnuFrame frame(ground);
  const auto at = [&](double col, double row, double h) {
    double lon = 0, lat = 0;
    rpc.Localize(col, row, h, &lon, &lat);
    const EnuPoint e = frame.FromGeodetic({lon, lat, h});
    return Eigen::Vector3d(e.east_m, e.north_m, e.up_m);
  };
  const Eigen::Vector3d low = at(g.pixel.col, g.pixel.row, ground.h_m - kHalfSpan);
  const Eigen::Vector3d high = at(g.pixel.col, g.pixel.row, ground.h_m + kHalfSpan);
  const Eigen::Vector3d next_row = at(g.pixel.col, g.pixel.row + 1, ground.h_m);
  const Eigen::Vector3d here = at(g.pixel.col, g.pixel.row, ground.h_m);
  g.to_satellite = (high - low).normalized();
  const Eigen::Vector2d track = (next_row - here).head<2>();
  if (!g.to_satellite.allFinite() || g.to_satellite.z() <= 1e-6 || !(track.norm() > 0)) {
    throw Error(ErrorCategory::kDegenerateGeometry, rpc.source + ": no usable line of sight at lon " +
                                                        std::to_string(ground.lon_deg) + ", lat " +
                                                        std::to_string(ground.lat_deg));
  }
  g.along_track = track.normalized();
  g.incidence_deg = std::acos(std::min(1.0, g.to_satellite.z())) / kDeg;
  double azimuth = std::atan2(g.to_satellite.x(), g.to_satellite.y()) / kDeg;
  if (azimuth < 0) azimuth += 360;
  g.satellite_azimuth_deg = azimuth;
  return g;
}

std::vector<bool> FootprintMask(const RpcModel& rpc, int width, int height, const GroundVolume& aoi) {
  const double h = 0.5 * (aoi.min_h_m + aoi.max_h_m);
  std::vector<bool> inside;
  inside.reserve(kFootprintGrid * kFootprintGrid);
  for (int j = 0; j < kFootprintGrid; ++j) {
    for (int i = 0; i < kFootprintGrid; ++i) {
      const double lon = aoi.min_lon_deg + (aoi.max_lon_deg - aoi.min_lon_deg) * i / (kFootprintGrid - 1);
      const double lat = aoi.min_lat_deg + (aoi.max_lat_deg - aoi.min_lat_deg) * j / (kFootprintGrid - 1);
      const ImagePoint p = rpc.Project(lon, lat, h);
      inside.push_back(p.col >= 0 && p.row >= 0 && p.col <= width - 1 && p.row <= height - 1);
    }
  }
  return inside;
}

GroundVolume CommonFootprint(const std::vector<ViewInfo>& views, double h, double min_h, double max_h) {
  if (views.empty()) throw Error(ErrorCategory::kInvalidInput, "common footprint: no images");
  GroundVolume box{-1e9, 1e9, -1e9, 1e9, min_h, max_h};
  for (const ViewInfo& v : views) {
    double min_lon = 1e9, max_lon = -1e9, min_lat = 1e9, max_lat = -1e9;
    for (const auto& [col, row] :
         {std::pair{0.0, 0.0}, {v.width - 1.0, 0.0}, {0.0, v.height - 1.0}, {v.width - 1.0, v.height - 1.0}}) {
      double lon = 0, lat = 0;
      v.rpc.Localize(col, row, h, &lon, &lat);
      min_lon = std::min(min_lon, lon);
      max_lon = std::max(max_lon, lon);
      min_lat = std::min(min_lat, lat);
      max_lat = std::max(max_lat, lat);
    }
    box.min_lon_deg = std::max(box.min_lon_deg, min_lon);
    box.max_lon_deg = std::min(box.max_lon_deg, max_lon);
    box.min_lat_deg = std::max(box.min_lat_deg, min_lat);
    box.max_lat_deg = std::min(box.max_lat_deg, max_lat);
  }
  if (!(box.min_lon_deg < box.max_lon_deg && box.min_lat_deg < box.max_lat_deg)) {
    std::string names;
    for (const ViewInfo& v : views) names += (names.empty() ? "" : ", ") + v.name;
    throw Error(ErrorCategory::kNoOverlap, "the images do not see a common area: " + names);
  }
  return box;
}

GroundVolume StereoFootprint(const std::vector<ViewInfo>& views, double h, double min_h, double max_h) {
  GroundVolume box{1e9, -1e9, 1e9, -1e9, min_h, max_h};
  for (std::size_t i = 0; i < views.size(); ++i) {
    for (std::size_t j = i + 1; j < views.size(); ++j) {
      GroundVolume pair;
      try {
        pair = CommonFootprint({views[i], views[j]}, h, min_h, max_h);
      } catch (const Error& e) {
        if (e.category() != ErrorCategory::kNoOverlap) throw;
        continue;
      }
      box.min_lon_deg = std::min(box.min_lon_deg, pair.min_lon_deg);
      box.max_lon_deg = std::max(box.max_lon_deg, pair.max_lon_deg);
      box.min_lat_deg = std::min(box.min_lat_deg, pair.min_lat_deg);
      box.max_lat_deg = std::max(box.max_lat_deg, pair.max_lat_deg);
    }
  }
  if (!(box.min_lon_deg < box.max_lon_deg)) {
    std::string names;
    for (const ViewInfo& v : views) names += (names.empty() ? "" : ", ") + v.name;
    throw Error(ErrorCategory::kNoOverlap, "no two images see a common area: " + names);
  }
  return box;
}

}  // namespace satstereo
