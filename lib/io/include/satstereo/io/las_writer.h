#pragma once

// Streams an ASPRS LAS 1.4 point cloud (R15), point data record format 6, one point at a time, so a
// city's cloud never sits in memory. Coordinates are stored as 32-bit integers at `scale` (1 mm by
// default) from an offset chosen from the first point (each coordinate floored to a multiple of
// 1 km), which keeps every point of a UTM zone's city within range. The CRS is an OGC WKT VLR (the
// header's WKT bit set, as format 6 requires). The header's counts and bounds are written on
// Commit(); the file appears only then.

#include <array>
#include <cstdint>
#include <memory>
#include <string>

namespace satstereo {

struct LasPoint {
  double x = 0, y = 0, z = 0;
  std::uint16_t intensity = 0;
  std::uint8_t classification = 1;  // ASPRS class (1: unclassified)
  std::uint8_t user_data = 0;
  std::uint16_t point_source_id = 0;
};

struct LasWriterOptions {
  double scale = 0.001;  // metres per integer step, for x, y and z
  std::string wkt;       // the CRS as OGC WKT (WKT1); "" writes no CRS record
  std::string generating_software = "satstereo";
  // The file creation date in the header (day of the year 1 - 366, year); 0: today's (UTC).
  int creation_day_of_year = 0, creation_year = 0;
};

class LasWriter {
 public:
  // Throws Error(kIo) when the file cannot be created, Error(kInvalidInput) for a scale that is not
  // finite and positive.
  LasWriter(const std::string& path, const LasWriterOptions& options = {});
  ~LasWriter();
  LasWriter(const LasWriter&) = delete;
  LasWriter& operator=(const LasWriter&) = delete;

  // Throws Error(kInvalidInput) naming the file for a non-finite coordinate or one too far from the
  // offset for 32 bits at the scale; Error(kIo) when writing fails.
  void Add(const LasPoint& point);
  std::uint64_t point_count() const;
  // The offset (set by the first point; zeros before).
  std::array<double, 3> offset() const;

  // Writes the header's counts and bounds and renames the file into place. Throws Error(kIo).
  void Commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace satstereo
