#include "satstereo/synth/pushbroom_camera.h"

#include <Eigen/Geometry>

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

}  // namespace satstereo
