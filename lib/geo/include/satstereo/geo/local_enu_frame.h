#pragma once

#include <memory>

#include "satstereo/geo/geodetic.h"

namespace satstereo {

// A local east-north-up Cartesian frame tangent to the WGS84 ellipsoid at a geodetic origin
// (GeographicLib::LocalCartesian: exact, no small-area approximation). Thread-safe for const use.
class LocalEnuFrame {
 public:
  // Throws Error(kInvalidInput) when the origin is not finite or |lat| > 90.
  explicit LocalEnuFrame(const GeodeticPoint& origin);
  ~LocalEnuFrame();
  LocalEnuFrame(const LocalEnuFrame& other);
  LocalEnuFrame& operator=(const LocalEnuFrame& other);

  const GeodeticPoint& origin() const { return origin_; }
  EnuPoint FromGeodetic(const GeodeticPoint& p) const;
  GeodeticPoint ToGeodetic(const EnuPoint& p) const;

 private:
  struct Impl;
  GeodeticPoint origin_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace satstereo
