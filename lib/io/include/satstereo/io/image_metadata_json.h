#pragma once

#include <nlohmann/json.hpp>

#include "satstereo/io/image_metadata.h"

namespace satstereo {

// The documented JSON form of ImageMetadata (the object `satstereo info --json` prints per image):
// path, driver, width, height, bands, data_type, bit_depth, acquisition_time (ISO 8601 or null),
// acquisition_time_source, sun_azimuth_deg, sun_elevation_deg, satellite_obliquity_deg,
// angle_to_north_deg (null when unknown), has_rpc, rpc (the raw RPC items, or null), geotransform
// (6 numbers or null), crs_wkt, nodata.
nlohmann::json ToJson(const ImageMetadata& metadata);

}  // namespace satstereo
