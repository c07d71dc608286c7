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
#include <vector>

namespace satstereo {

// At most this many extra float fields per point (LasWriterOptions::extra_bytes).
inline constexpr std::size_t kMaxLasExtraFields = 8;

struct LasPoint {
  double x = 0, y = 0, z = 0;
  std::uint16_t intensity = 0;
  std::uint8_t classification = 1;  // ASPRS class (1: unclassified)
  std::uint8_t user_data = 0;
  std::uint16_t point_source_id = 0;
  double gps_time = 0;                            // seconds, as LasWriterOptions::adjusted_standard_gps_time says
  std::array<float, kMaxLasExtraFields> extra{};  // the values of LasWriterOptions::extra_bytes, in order
};

// An extra per-point field (LAS 1.4 "extra bytes"), a float32 that readers find by its name.
struct LasExtraField {
  std::string name;         // at most 32 characters
  std::string description;  // at most 32 characters
};

struct LasWriterOptions {
  double scale = 0.001;  // metres per integer step, for x, y and z
  std::string wkt;       // the CRS as OGC WKT (WKT1); "" writes no CRS record
  std::string generating_software = "satstereo";
  // Points' GPS times are adjusted standard GPS time (GPS seconds - 1e9, global encoding bit 0), not
  // GPS week seconds.
  bool adjusted_standard_gps_time = false;
  // Float32 fields after each record, described in an extra bytes VLR (LASF_Spec, record 4).
  std::vector<LasExtraField> extra_bytes;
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
