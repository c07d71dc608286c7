#include "satstereo/pipeline/pipeline_config.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

#include "satstereo/core/check.h"
#include "satstereo/core/error.h"
#include "satstereo/geo/projected_crs.h"

namespace satstereo {

bool MatchingConfig::SetByEachJob(const char* key) {
  for (const char* set : {"min_disparity", "max_disparity", "p2_gamma", "memory_budget_mb"}) {
    if (std::strcmp(key, set) == 0) return true;
  }
  return false;
}

SgmOptions MatchingConfig::ForTile(double left_step, int pairs) const {
  SgmOptions o = sgm;
  // At least one grey level: a flat crop (step 0) must not make every P2 P1.
  o.p2_gamma = p2_gamma > 0.0 ? p2_gamma * std::max(left_step, 1.0) : 0.0;
  if (pairs >= many_pairs) o.uniqueness_percent = uniqueness_percent_many_pairs;
  return o;
}

bool PipelineConfig::Check(std::string* why) const {
  if (images.size() < 2)
    return CheckFailed(why, "stereo needs at least two images, got " + std::to_string(images.size()));
  if (!labels.empty() && labels.size() != images.size()) {
    return CheckFailed(why, "give one label image per image (" + std::to_string(images.size()) + "), got " +
                                std::to_string(labels.size()));
  }
  if ((aoi_lonlat ? 1 : 0) + (aoi_map ? 1 : 0) + (roi_px ? 1 : 0) > 1) {
    return CheckFailed(why, "give one of aoi_lonlat, aoi_map and roi_px");
  }
  if (roi_px && !((*roi_px)[2] > 0 && (*roi_px)[3] > 0 && (*roi_px)[0] >= 0 && (*roi_px)[1] >= 0)) {
    return CheckFailed(why, "roi_px must be X Y W H with X, Y >= 0 and W, H > 0");
  }
  if (aoi_lonlat) {
    const auto& a = *aoi_lonlat;
    if (!(a[0] < a[2] && a[1] < a[3] && a[0] >= -180 && a[2] <= 180 && a[1] >= -90 && a[3] <= 90)) {
      return CheckFailed(why, "aoi_lonlat must be LON_MIN LAT_MIN LON_MAX LAT_MAX with min < max");
    }
  }
  if (aoi_map && !((*aoi_map)[0] < (*aoi_map)[2] && (*aoi_map)[1] < (*aoi_map)[3])) {
    return CheckFailed(why, "aoi_map must be E_MIN N_MIN E_MAX N_MAX with min < max");
  }
  if (aoi_map && epsg == 0) return CheckFailed(why, "aoi_map needs epsg (the CRS of its coordinates)");
  if (epsg < 0) return CheckFailed(why, "epsg must be an EPSG code or 0, got " + std::to_string(epsg));
  if (epsg != 0) {
    try {
      ProjectedCrs::FromEpsg(epsg);
    } catch (const Error& e) {
      return CheckFailed(why, std::string("epsg: ") + e.what());
    }
  }
  if (resolution_m != 0 && !(resolution_m >= 0.01)) {
    char text[96];
    std::snprintf(text, sizeof(text), "resolution_m must be 0 (the first image's GSD) or at least 0.01 m, got %.4g",
                  resolution_m);
    return CheckFailed(why, text);
  }
  if (height_range && !((*height_range)[0] < (*height_range)[1]))
    return CheckFailed(why, "height_range must be HMIN < HMAX");
  if (height_range && !dem.empty()) return CheckFailed(why, "give height_range or dem, not both");
  if (!geoid.empty() && dem.empty()) return CheckFailed(why, "geoid needs dem");
  if (vertical_datum.empty()) return CheckFailed(why, "vertical_datum must be ellipsoid, egm96 or a geoid grid's path");
  for (const auto& p : pairs) {
    const int n = static_cast<int>(images.size());
    if (p[0] < 0 || p[1] < 0 || p[0] >= n || p[1] >= n || p[0] == p[1]) {
      return CheckFailed(why, "pairs must name two different images by index 0.." + std::to_string(n - 1));
    }
  }
  if (tile_size_px != 0 && (tile_size_px < 64 || tile_size_px > 8192)) {
    return CheckFailed(why, "tile_size_px must be 0 (automatic) or in [64, 8192]");
  }
  if (!CheckFieldRanges(*this, why)) return false;
  std::string sub;
  if (!matching.sgm.Check(&sub)) return CheckFailed(why, "matching: " + sub);
  if (!CheckFieldRanges(matching, why, "matching.")) return false;
  if (!selection.Check(&sub)) return CheckFailed(why, "selection: " + sub);
  if (!triangulation.Check(&sub)) return CheckFailed(why, "triangulation: " + sub);
  if (!label_consistency.Check(&sub)) return CheckFailed(why, "label_consistency: " + sub);
  if (!fusion.Check(&sub)) return CheckFailed(why, "fusion: " + sub);
  if (!flat_regions.Check(&sub)) return CheckFailed(why, "flat_regions: " + sub);
  return true;
}

std::string PipelineConfigKeysMarkdown() { return FieldTable(PipelineConfig{}); }

}  // namespace satstereo
