#pragma once

#include <array>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/io/pixel_type.h"

namespace satstereo {

// A UTC date-time as written in image metadata.
struct AcquisitionTime {
  int year = 0;
  int month = 0;  // 1..12
  int day = 0;    // 1..31
  int hour = 0;
  int minute = 0;
  double second = 0.0;
  // "2013-06-29T06:37:14.4Z" (fractional seconds only when present).
  std::string ToIso8601() const;
};

// An acquisition time in a record (image_metadata_json.cc): ISO 8601; from_json throws
// nlohmann::json::exception for text ParseAcquisitionTime does not take.
void to_json(nlohmann::json& j, const AcquisitionTime& time);
void from_json(const nlohmann::json& j, AcquisitionTime& time);

// What satstereo needs to know about an image before using it, read through GDAL.
struct ImageMetadata {
  std::string path;
  std::string driver;  // GDAL short name: "NITF", "GTiff", "PNG", ...
  int width = 0;
  int height = 0;
  int band_count = 0;
  PixelType pixel_type = PixelType::kUInt8;  // of band 1
  int bit_depth = 8;                         // significant bits (NITF ABPP, TIFF NBITS)

  std::optional<AcquisitionTime> acquisition_time;
  // Where the time came from: "NITF STDIDC", "NITF IDATIM", "TIFFTAG_DATETIME", "Pleiades/SPOT dataset id".
  std::string acquisition_time_source;

  // From NITF USE00A when present (STDI-0002 Appendix D): degrees.
  std::optional<double> sun_azimuth_deg;
  std::optional<double> sun_elevation_deg;
  std::optional<double> satellite_obliquity_deg;  // OBL_ANG: off-nadir angle of the line of sight
  std::optional<double> angle_to_north_deg;       // ANGLE_TO_NORTH

  // The raw items of GDAL's RPC metadata domain (NITF RPC00B, GeoTIFF RPC tag, .RPB, _RPC.TXT).
  bool has_rpc = false;
  std::map<std::string, std::string> rpc;
  std::string rpc_source;  // "image" for the image's own RPC, or the external RPC file (CLI --rpc)

  std::optional<std::array<double, 6>> geotransform;
  std::string crs_wkt;
  std::optional<double> nodata;
  // Per band: what it holds and its unit, as the file says ("" when it does not).
  std::vector<std::string> band_descriptions, band_units;
  std::vector<std::string> category_names;  // of band 1, by value
};

// Opens the image, checks that its pixels can be read to the end (a truncated file is an error here,
// not later), and collects its metadata. Throws Error(kIo) naming the file. An image without RPC is
// not an error: has_rpc is false.
ImageMetadata ReadImageMetadata(const std::string& path);

// Parses the date-time forms found in image metadata: "CCYYMMDDhhmmss" (NITF), "YYYY:MM:DD HH:MM:SS"
// (TIFF), ISO 8601 "YYYY-MM-DDTHH:MM:SS[.s][Z]". Returns nullopt when the text is none of them or
// names an impossible date.
std::optional<AcquisitionTime> ParseAcquisitionTime(const std::string& text);

}  // namespace satstereo
