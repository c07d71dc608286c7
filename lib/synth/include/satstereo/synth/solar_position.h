#pragma once

namespace satstereo {

struct SunAngles {
  double azimuth_deg = 0;    // clockwise from north
  double elevation_deg = 0;  // above the horizon (no refraction)
};

// The sun's position for a UTC date-time at a place: the low-precision solar coordinates of the
// Astronomical Almanac (good to about 0.01 degree from 1950 to 2050), local hour angle from the
// Greenwich mean sidereal time.
SunAngles SunPosition(int year, int month, int day, double utc_hours, double lon_deg, double lat_deg);

// Days since 2000-01-01 12:00 UTC (J2000.0) of a Gregorian UTC date-time.
double DaysSinceJ2000(int year, int month, int day, double utc_hours);

}  // namespace satstereo
