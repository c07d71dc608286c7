#include "satstereo/geo/local_enu_frame.h"

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <string>

#include "satstereo/core/error.h"

namespace satstereo {

struct LocalEnuFrame::Impl {
  GeographicLib::LocalCartesian cartesian;
};

LocalEnuFrame::LocalEnuFrame(const GeodeticPoint& origin) : origin_(origin) {
  if (!std::isfinite(origin.lon_deg) || !std::isfinite(origin.lat_deg) || !std::isfinite(origin.h_m) ||
      std::abs(origin.lat_deg) > 90.0) {
    throw Error(ErrorCategory::kInvalidInput, "ENU frame origin (lon " + std::to_string(origin.lon_deg) + ", lat " +
                                                  std::to_string(origin.lat_deg) + ", h " + std::to_string(origin.h_m) +
                                                  ") is not a valid geodetic point");
  }
  impl_ = std::make_unique<Impl>(Impl{
      GeographicLib::LocalCartesian(origin.lat_deg, origin.lon_deg, origin.h_m, GeographicLib::Geocentric::WGS84())});
}

LocalEnuFrame::~LocalEnuFrame() = default;
LocalEnuFrame::LocalEnuFrame(const LocalEnuFrame& other)
    : origin_(other.origin_), impl_(std::make_unique<Impl>(*other.impl_)) {}
LocalEnuFrame& LocalEnuFrame::operator=(const LocalEnuFrame& other) {
  if (this != &other) {
    origin_ = other.origin_;
    impl_ = std::make_unique<Impl>(*other.impl_);
  }
  return *this;
}

EnuPoint LocalEnuFrame::FromGeodetic(const GeodeticPoint& p) const {
  EnuPoint out;
  impl_->cartesian.Forward(p.lat_deg, p.lon_deg, p.h_m, out.east_m, out.north_m, out.up_m);
  return out;
}

GeodeticPoint LocalEnuFrame::ToGeodetic(const EnuPoint& p) const {
  GeodeticPoint out;
  impl_->cartesian.Reverse(p.east_m, p.north_m, p.up_m, out.lat_deg, out.lon_deg, out.h_m);
  return out;
}

}  // namespace satstereo
