#include "satstereo/synth/solar_position.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace satstereo {

double DaysSinceJ2000(int year, int month, int day, double utc_hours) {
  // Julian day number of the civil date (Fliegel & Van Flandern), then the fraction of the day.
  const int a = (14 - month) / 12;
  const int y = year + 4800 - a;
  const int m = month + 12 * a - 3;
  const long jdn = day + (153 * m + 2) / 5 + 365L * y + y / 4 - y / 100 + y / 400 - 32045;
  const double jd = static_cast<double>(jdn) - 0.5 + utc_hours / 24.0;
  return jd - 2451545.0;
}

SunAngles SunPosition(int year, int month, int day, double utc_hours, double lon_deg, double lat_deg) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  const double n = DaysSinceJ2000(year, month, day, utc_hours);
  const double mean_longitude = std::fmod(280.460 + 0.9856474 * n, 360.0);
  const double anomaly = std::fmod(357.528 + 0.9856003 * n, 360.0) * kDeg;
  const double ecliptic_longitude = (mean_longitude + 1.915 * std::sin(anomaly) + 0.020 * std::sin(2 * anomaly)) * kDeg;
  const double obliquity = (23.439 - 0.0000004 * n) * kDeg;
  const double right_ascension =
      std::atan2(std::cos(obliquity) * std::sin(ecliptic_longitude), std::cos(ecliptic_longitude));
  const double declination = std::asin(std::sin(obliquity) * std::sin(ecliptic_longitude));
  const double gmst_hours = std::fmod(18.697374558 + 24.06570982441908 * n, 24.0);
  const double hour_angle = (gmst_hours * 15.0 + lon_deg) * kDeg - right_ascension;
  const double lat = lat_deg * kDeg;
  const double sin_el =
      std::sin(lat) * std::sin(declination) + std::cos(lat) * std::cos(declination) * std::cos(hour_angle);
  SunAngles sun;
  sun.elevation_deg = std::asin(std::clamp(sin_el, -1.0, 1.0)) / kDeg;
  const double az =
      std::atan2(-std::sin(hour_angle), std::tan(declination) * std::cos(lat) - std::sin(lat) * std::cos(hour_angle));
  sun.azimuth_deg = std::fmod(az / kDeg + 360.0, 360.0);
  return sun;
}

}  // namespace satstereo
