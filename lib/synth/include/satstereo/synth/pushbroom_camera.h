#pragma once

#include <Eigen/Core>

#include "satstereo/geo/local_enu_frame.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// A linear pushbroom camera (Gupta & Hartley 1997) in a local ENU frame: the satellite moves on a
// straight line at constant velocity with constant attitude; each image row is one exposure of the
// detector line at time t = (row - row0) / line_rate. Pixel convention of RPC00B: the centre of the
// first pixel is (0, 0).
struct PushbroomCamera {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // satellite at t = 0, ENU metres
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // ENU metres per second
  // Columns: the camera x axis (along the detector line), y (normal of the plane the detector line
  // sweeps, close to the velocity) and z (optical axis), in ENU.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double focal_px = 1;  // focal length in detector pixels
  double col0 = 0;      // column of the optical axis
  double row0 = 0;      // row exposed at t = 0
  double line_rate_hz = 1;

  // Ground (ENU) to pixel, closed form: the exposure time puts the point in the sensor plane.
  ImagePoint Project(const Eigen::Vector3d& enu) const;
  // The viewing ray of a pixel: origin (the satellite at that row's time) and unit direction.
  void Ray(double col, double row, Eigen::Vector3d* origin, Eigen::Vector3d* direction) const;
};

// A WorldView-3-like satellite (617 km orbit, 7.5 km/s) `incidence_deg` off the zenith of the ENU
// origin in direction `azimuth_deg` (clockwise from north), flying along `heading_deg`, looking at
// the origin; pixels of `gsd_m` across and along the track. col0 and row0 are left at 0.
PushbroomCamera SatelliteCamera(double incidence_deg, double azimuth_deg, double heading_deg, double gsd_m);

// Sets col0 and row0 so that the image begins where the projection of a square of `side_m` around
// the ENU origin (at height 0) begins, and gives the size of the image that holds that projection.
void FrameSquare(double side_m, PushbroomCamera* camera, int* width, int* height);

// The camera seen through geodetic coordinates, plus an optional pointing bias added to its pixels:
// what an RPC is fitted to.
struct GeodeticPushbroom {
  const PushbroomCamera* camera = nullptr;
  const LocalEnuFrame* frame = nullptr;
  double bias_col = 0, bias_row = 0;
  ImagePoint operator()(const GeodeticPoint& p) const;
};

}  // namespace satstereo
