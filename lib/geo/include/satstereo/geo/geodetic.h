#pragma once

namespace satstereo {

// A point on the WGS84 ellipsoid: longitude and latitude in degrees, ellipsoidal height in metres.
// The order (lon, lat, h) is the RPC order and is used everywhere in satstereo.
struct GeodeticPoint {
  double lon_deg = 0.0;
  double lat_deg = 0.0;
  double h_m = 0.0;
};

// A point of a local east-north-up frame, in metres.
struct EnuPoint {
  double east_m = 0.0;
  double north_m = 0.0;
  double up_m = 0.0;
};

}  // namespace satstereo
