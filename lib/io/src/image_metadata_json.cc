#include "satstereo/io/image_metadata_json.h"

#include <cmath>

namespace satstereo {

namespace {
nlohmann::json OptionalNumber(const std::optional<double>& value) {
  if (!value) return nullptr;
  return *value;
}
}  // namespace

void to_json(nlohmann::json& j, const AcquisitionTime& time) { j = time.ToIso8601(); }

void from_json(const nlohmann::json& j, AcquisitionTime& time) {
  const std::optional<AcquisitionTime> parsed = ParseAcquisitionTime(j.get<std::string>());
  if (!parsed) throw nlohmann::json::other_error::create(501, "not an ISO 8601 date and time: " + j.dump(), &j);
  time = *parsed;
}

nlohmann::json ToJson(const ImageMetadata& m) {
  nlohmann::json j;
  j["path"] = m.path;
  j["driver"] = m.driver;
  j["width"] = m.width;
  j["height"] = m.height;
  j["bands"] = m.band_count;
  j["data_type"] = EnumName(m.pixel_type);
  j["bit_depth"] = m.bit_depth;
  j["acquisition_time"] = m.acquisition_time ? nlohmann::json(m.acquisition_time->ToIso8601()) : nlohmann::json();
  j["acquisition_time_source"] = m.acquisition_time ? nlohmann::json(m.acquisition_time_source) : nlohmann::json();
  j["sun_azimuth_deg"] = OptionalNumber(m.sun_azimuth_deg);
  j["sun_elevation_deg"] = OptionalNumber(m.sun_elevation_deg);
  j["satellite_obliquity_deg"] = OptionalNumber(m.satellite_obliquity_deg);
  j["angle_to_north_deg"] = OptionalNumber(m.angle_to_north_deg);
  j["has_rpc"] = m.has_rpc;
  j["rpc"] = m.has_rpc ? nlohmann::json(m.rpc) : nlohmann::json();
  j["rpc_source"] = m.has_rpc ? nlohmann::json(m.rpc_source) : nlohmann::json();
  j["geotransform"] = m.geotransform ? nlohmann::json(*m.geotransform) : nlohmann::json();
  j["crs_wkt"] = m.crs_wkt;
  j["band_descriptions"] = m.band_descriptions;
  j["band_units"] = m.band_units;
  nlohmann::json categories = nlohmann::json::object();  // value -> name, the named ones
  for (std::size_t v = 0; v < m.category_names.size(); ++v) {
    if (!m.category_names[v].empty()) categories[std::to_string(v)] = m.category_names[v];
  }
  j["categories"] = categories;
  // NaN is not JSON: a NaN nodata is written as the string "nan".
  if (!m.nodata) {
    j["nodata"] = nullptr;
  } else if (std::isnan(*m.nodata)) {
    j["nodata"] = "nan";
  } else {
    j["nodata"] = *m.nodata;
  }
  return j;
}

}  // namespace satstereo
