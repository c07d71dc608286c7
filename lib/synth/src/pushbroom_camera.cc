#include "satstereo/synth/pushbroom_camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace satstereo {

ImagePoint PushbroomCamera::Project(const Eigen::Vector3d& enu) const {
  const Eigen::Vector3d y = rotation.col(1);
  const double t = y.dot(enu - position) / y.dot(velocity);
  const Eigen::Vector3d relative = enu - position - t * velocity;
  const double xc = rotation.col(0).dot(relative), zc = rotation.col(2).dot(relative);
  return ImagePoint{col0 + focal_px * xc / zc, row0 + t * line_rate_hz};
}

void PushbroomCamera::Ray(double col, double row, Eigen::Vector3d* origin, Eigen::Vector3d* direction) const {
  const double t = (row - row0) / line_rate_hz;
  *origin = position + t * velocity;
  *direction = (rotation * Eigen::Vector3d((col - col0) / focal_px, 0.0, 1.0)).normalized();
}

ImagePoint GeodeticPushbroom::operator()(const GeodeticPoint& p) const {
  const EnuPoint e = frame->FromGeodetic(p);
  ImagePoint q = camera->Project(Eigen::Vector3d(e.east_m, e.north_m, e.up_m));
  q.col += bias_col;
  q.row += bias_row;
  return q;
}

namespace {
constexpr double kDegrees = 3.14159265358979323846 / 180.0;
constexpr double kOrbitAltitudeM = 617e3;  // WorldView-3
constexpr double kOrbitSpeedMs = 7500.0;
}  // namespace

PushbroomCamera SatelliteCamera(double incidence_deg, double azimuth_deg, double heading_deg, double gsd_m) {
  const double th = incidence_deg * kDegrees, ph = azimuth_deg * kDegrees, hd = heading_deg * kDegrees;
  const Eigen::Vector3d towards(std::sin(th) * std::sin(ph), std::sin(th) * std::cos(ph), std::cos(th));
  const double range = kOrbitAltitudeM / std::cos(th);
  PushbroomCamera cam;
  cam.position = range * towards;
  cam.velocity = kOrbitSpeedMs * Eigen::Vector3d(std::sin(hd), std::cos(hd), 0.0);
  const Eigen::Vector3d z = -towards;
  const Eigen::Vector3d y = (cam.velocity - cam.velocity.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  cam.rotation.col(0) = x;
  cam.rotation.col(1) = y;
  cam.rotation.col(2) = z;
  cam.focal_px = range / gsd_m;
  // Rows per second so that a row is gsd on flat ground along the sweep direction.
  const Eigen::Vector3d g = Eigen::Vector3d(y.x(), y.y(), 0.0).normalized();
  cam.line_rate_hz = y.dot(cam.velocity) / (y.dot(g) * gsd_m);
  return cam;
}

void FrameSquare(double side_m, PushbroomCamera* camera, int* width, int* height) {
  double min_c = 1e300, max_c = -1e300, min_r = 1e300, max_r = -1e300;
  for (const double ex : {-0.5, 0.5}) {
    for (const double ny : {-0.5, 0.5}) {
      const ImagePoint q = camera->Project(Eigen::Vector3d(ex * side_m, ny * side_m, 0.0));
      min_c = std::min(min_c, q.col);
      max_c = std::max(max_c, q.col);
      min_r = std::min(min_r, q.row);
      max_r = std::max(max_r, q.row);
    }
  }
  camera->col0 = -std::floor(min_c);
  camera->row0 = -std::floor(min_r);
  *width = static_cast<int>(std::ceil(max_c) - std::floor(min_c)) + 1;
  *height = static_cast<int>(std::ceil(max_r) - std::floor(min_r)) + 1;
}

}  // namespace satstereo
