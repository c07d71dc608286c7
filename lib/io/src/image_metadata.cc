#include "satstereo/io/image_metadata.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "satstereo/io/raster_dataset.h"

namespace satstereo {

namespace {

bool ValidDate(const AcquisitionTime& t) {
  return t.year >= 1950 && t.year <= 2200 && t.month >= 1 && t.month <= 12 && t.day >= 1 && t.day <= 31 &&
         t.hour >= 0 && t.hour <= 23 && t.minute >= 0 && t.minute <= 59 && t.second >= 0.0 && t.second < 61.0;
}

int Digits(const std::string& s, std::size_t pos, std::size_t n) { return std::stoi(s.substr(pos, n)); }

std::optional<double> ParseNumber(const std::map<std::string, std::string>& md, const std::string& key) {
  const auto it = md.find(key);
  if (it == md.end()) return std::nullopt;
  const std::string& text = it->second;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !std::isfinite(value)) return std::nullopt;
  // Trailing blanks are NITF padding; anything else means the field is not a number.
  for (const char* p = end; *p != '\0'; ++p) {
    if (*p != ' ') return std::nullopt;
  }
  return value;
}

bool AllDigits(const std::string& s, std::size_t pos, std::size_t n) {
  if (pos + n > s.size()) return false;
  for (std::size_t i = pos; i < pos + n; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
  }
  return true;
}

// "DS_PHR1A_", "DS_PHR1B_", "DS_SPOT6_", "DS_SPOT7_" followed by CCYYMMDDhhmmss and an optional
// tenth of a second.
std::optional<AcquisitionTime> FindDatasetIdTime(const std::string& text) {
  static const char* const kPrefixes[] = {"DS_PHR1A_", "DS_PHR1B_", "DS_SPOT6_", "DS_SPOT7_"};
  for (const char* prefix : kPrefixes) {
    for (auto pos = text.find(prefix); pos != std::string::npos; pos = text.find(prefix, pos + 1)) {
      const std::size_t start = pos + std::strlen(prefix);
      if (!AllDigits(text, start, 14)) continue;
      auto t = ParseAcquisitionTime(text.substr(start, 14));
      if (!t) continue;
      if (AllDigits(text, start + 14, 1)) t->second += (text[start + 14] - '0') / 10.0;
      return t;
    }
  }
  return std::nullopt;
}

void FindAcquisitionTime(const RasterDataset& raster, const std::map<std::string, std::string>& md,
                         ImageMetadata* out) {
  // NITF: STDIDC's ACQUISITION_DATE is the collection time; IDATIM is the image date-time, which
  // producers set to the acquisition too (and GDAL to the file creation when it knows nothing better).
  const std::pair<const char*, const char*> keys[] = {
      {"NITF_STDIDC_ACQUISITION_DATE", "NITF STDIDC"},
      {"NITF_IDATIM", "NITF IDATIM"},
      {"TIFFTAG_DATETIME", "TIFFTAG_DATETIME"},
  };
  for (const auto& [key, source] : keys) {
    const auto it = md.find(key);
    if (it == md.end()) continue;
    if (auto t = ParseAcquisitionTime(it->second)) {
      out->acquisition_time = t;
      out->acquisition_time_source = source;
      return;
    }
  }
  // Pléiades / SPOT products carry the acquisition in their dataset identifier,
  // "DS_PHR1B_201306290637144_..." = 2013-06-29 06:37:14.4 UTC, in the DIMAP or GML metadata.
  for (const std::string& domain : raster.MetadataDomains()) {
    for (const auto& [key, value] : raster.Metadata(domain)) {
      if (auto t = FindDatasetIdTime(key + "=" + value)) {
        out->acquisition_time = t;
        out->acquisition_time_source = "Pleiades/SPOT dataset id";
        return;
      }
    }
  }
}

}  // namespace

std::string AcquisitionTime::ToIso8601() const {
  // Whole milliseconds, truncated (14.9999999993 is 14.999, never "15.000" with a carry the fields
  // above would not see); the epsilon keeps 14.4 from reading as 14.399.
  const auto ms = static_cast<long long>(std::floor(second * 1000.0 + 1e-6));
  char buffer[64];
  if (ms % 1000 == 0) {
    std::snprintf(buffer, sizeof(buffer), "%04d-%02d-%02dT%02d:%02d:%02lldZ", year, month, day, hour, minute,
                  ms / 1000);
    return buffer;
  }
  std::snprintf(buffer, sizeof(buffer), "%04d-%02d-%02dT%02d:%02d:%02lld.%03lld", year, month, day, hour, minute,
                ms / 1000, ms % 1000);
  std::string text(buffer);
  while (text.back() == '0') text.pop_back();  // 14.400 -> 14.4
  return text + "Z";
}

std::optional<AcquisitionTime> ParseAcquisitionTime(const std::string& raw) {
  std::string text = raw;
  while (!text.empty() && text.back() == ' ') text.pop_back();
  AcquisitionTime t;
  if (text.size() == 14 && AllDigits(text, 0, 14)) {  // CCYYMMDDhhmmss
    t.year = Digits(text, 0, 4);
    t.month = Digits(text, 4, 2);
    t.day = Digits(text, 6, 2);
    t.hour = Digits(text, 8, 2);
    t.minute = Digits(text, 10, 2);
    t.second = Digits(text, 12, 2);
  } else if (text.size() >= 19 && AllDigits(text, 0, 4) && AllDigits(text, 5, 2) && AllDigits(text, 8, 2) &&
             AllDigits(text, 11, 2) && AllDigits(text, 14, 2) && AllDigits(text, 17, 2) && text[13] == ':' &&
             text[16] == ':') {
    const bool tiff = text[4] == ':' && text[7] == ':' && text[10] == ' ';  // YYYY:MM:DD HH:MM:SS
    const bool iso = text[4] == '-' && text[7] == '-' && (text[10] == 'T' || text[10] == ' ');
    if (!tiff && !iso) return std::nullopt;
    std::size_t end = 19;
    if (iso && end < text.size() && text[end] == '.') {  // fractional seconds
      ++end;
      while (end < text.size() && std::isdigit(static_cast<unsigned char>(text[end]))) ++end;
    }
    if (iso && end < text.size() && text[end] == 'Z') ++end;
    if (end != text.size() || (tiff && text.size() != 19)) return std::nullopt;
    t.year = Digits(text, 0, 4);
    t.month = Digits(text, 5, 2);
    t.day = Digits(text, 8, 2);
    t.hour = Digits(text, 11, 2);
    t.minute = Digits(text, 14, 2);
    t.second = std::stod(text.substr(17, end - 17));
  } else {
    return std::nullopt;
  }
  if (!ValidDate(t)) return std::nullopt;
  return t;
}

ImageMetadata ReadImageMetadata(const std::string& path) {
  RasterDataset raster(path);
  raster.CheckReadable();

  ImageMetadata out;
  out.path = path;
  out.driver = raster.driver_name();
  out.width = raster.width();
  out.height = raster.height();
  out.band_count = raster.band_count();
  out.pixel_type = raster.pixel_type(1);
  out.bit_depth = raster.bit_depth(1);
  out.geotransform = raster.geotransform();
  out.crs_wkt = raster.crs_wkt();
  out.nodata = raster.nodata(1);
  for (int b = 1; b <= out.band_count; ++b) {
    out.band_descriptions.push_back(raster.band_description(b));
    out.band_units.push_back(raster.band_unit(b));
  }
  out.category_names = raster.category_names(1);

  const auto md = raster.Metadata("");
  FindAcquisitionTime(raster, md, &out);
  out.sun_azimuth_deg = ParseNumber(md, "NITF_USE00A_SUN_AZ");
  out.sun_elevation_deg = ParseNumber(md, "NITF_USE00A_SUN_EL");
  out.satellite_obliquity_deg = ParseNumber(md, "NITF_USE00A_OBL_ANG");
  out.angle_to_north_deg = ParseNumber(md, "NITF_USE00A_ANGLE_TO_NORTH");

  out.rpc = raster.Metadata("RPC");
  out.has_rpc = !out.rpc.empty();
  if (out.has_rpc) out.rpc_source = "image";
  return out;
}

}  // namespace satstereo
