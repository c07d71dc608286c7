#include "satstereo/geo/projected_crs.h"

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "proj_context.h"
#include "satstereo/core/error.h"
#include "satstereo/geo/crs.h"

namespace satstereo {

using internal::PjDeleter;
using internal::ProjContext;

namespace {

constexpr const char* kWgs84 = "EPSG:4326";

std::string EpsgText(int epsg) { return "EPSG:" + std::to_string(epsg); }

[[noreturn]] void Refused(int epsg, const std::string& why) {
  throw Error(ErrorCategory::kInvalidInput, EpsgText(epsg) + " " + why);
}

// WGS 84 -> the CRS, one per thread and code: PROJ objects are not thread-safe.
const CrsTransform& TransformTo(int epsg) {
  thread_local std::unordered_map<int, std::unique_ptr<CrsTransform>> transforms;
  std::unique_ptr<CrsTransform>& t = transforms[epsg];
  if (!t) t = std::make_unique<CrsTransform>(kWgs84, EpsgText(epsg));
  return *t;
}

bool Finite(double a, double b) { return std::isfinite(a) && std::isfinite(b); }

// Reads a code from PROJ's database and checks that it is a CRS a grid can be in.
void ReadFromDatabase(int epsg, std::string* name, AreaOfUse* area) {
  ProjContext context;
  std::unique_ptr<PJ, PjDeleter> crs(
      proj_create_from_database(context.get(), "EPSG", std::to_string(epsg).c_str(), PJ_CATEGORY_CRS, 0, nullptr));
  if (!crs) Refused(epsg, "is not a CRS in PROJ's database");
  const char* crs_name = proj_get_name(crs.get());
  *name = EpsgText(epsg) + " (" + (crs_name != nullptr ? crs_name : "") + ")";
  if (proj_get_type(crs.get()) != PJ_TYPE_PROJECTED_CRS) {
    Refused(epsg, "(" + std::string(crs_name != nullptr ? crs_name : "") +
                      ") is not a projected CRS: the grid needs eastings and northings in metres");
  }
  std::unique_ptr<PJ, PjDeleter> cs(proj_crs_get_coordinate_system(context.get(), crs.get()));
  if (!cs || proj_cs_get_axis_count(context.get(), cs.get()) != 2) {
    Refused(epsg, "has no two-axis coordinate system");
  }
  bool east = false, north = false;
  for (int a = 0; a < 2; ++a) {
    const char* direction = nullptr;
    const char* unit = nullptr;
    double to_metres = 0;
    proj_cs_get_axis_info(context.get(), cs.get(), a, nullptr, nullptr, &direction, &to_metres, &unit, nullptr,
                          nullptr);
    if (to_metres != 1.0) {
      Refused(epsg, "(" + std::string(crs_name != nullptr ? crs_name : "") + ") counts in " +
                        (unit != nullptr ? unit : "another unit") + ", not metres");
    }
    const std::string d = direction != nullptr ? direction : "";
    east = east || d == "east";
    north = north || d == "north";
  }
  if (!east || !north) {
    Refused(epsg, "(" + std::string(crs_name != nullptr ? crs_name : "") +
                      ") does not have east and north axes (a polar CRS?): a north-up grid cannot be laid in it");
  }
  const char* area_name = nullptr;
  if (proj_get_area_of_use(context.get(), crs.get(), &area->west_deg, &area->south_deg, &area->east_deg,
                           &area->north_deg, &area_name) &&
      area->west_deg > -1000) {
    area->name = area_name != nullptr ? area_name : "";
  } else {
    *area = AreaOfUse{};
  }
  // The operation from WGS 84 must exist; building it here makes a bad code fail at once.
  (void)TransformTo(epsg);
}

}  // namespace

bool AreaOfUse::Contains(double lon_deg, double lat_deg) const {
  if (!(lat_deg >= south_deg && lat_deg <= north_deg)) return false;
  const double lon = std::remainder(lon_deg, 360.0);
  if (west_deg <= east_deg) return lon >= west_deg && lon <= east_deg;
  return lon >= west_deg || lon <= east_deg;
}

ProjectedCrs::ProjectedCrs(const UtmZone& zone) : epsg_(zone.Epsg()), utm_(zone), name_(zone.Name()) {}

ProjectedCrs ProjectedCrs::FromEpsg(int epsg) {
  if ((epsg > 32600 && epsg <= 32660) || (epsg > 32700 && epsg <= 32760) || epsg == 32661 || epsg == 32761) {
    return ProjectedCrs(UtmZoneFromEpsg(epsg));
  }
  static std::mutex mutex;
  static std::map<int, ProjectedCrs> known;
  const std::lock_guard<std::mutex> lock(mutex);
  const auto found = known.find(epsg);
  if (found != known.end()) return found->second;
  ProjectedCrs crs;
  crs.epsg_ = epsg;
  crs.utm_.reset();
  AreaOfUse area;
  ReadFromDatabase(epsg, &crs.name_, &area);
  crs.area_ = area;
  known.emplace(epsg, crs);
  return crs;
}

MapPoint ProjectedCrs::Forward(double lon_deg, double lat_deg) const {
  if (utm_) return GeodeticToUtm(lon_deg, lat_deg, *utm_);
  if (!Finite(lon_deg, lat_deg) || std::abs(lat_deg) > 90.0) {
    throw Error(ErrorCategory::kInvalidInput, "(lon " + std::to_string(lon_deg) + ", lat " + std::to_string(lat_deg) +
                                                  ") is not a valid geographic position");
  }
  double x = lon_deg, y = lat_deg;
  try {
    TransformTo(epsg_).Forward(&x, &y, nullptr);
  } catch (const Error& e) {
    throw Error(ErrorCategory::kInvalidInput, "(lon " + std::to_string(lon_deg) + ", lat " + std::to_string(lat_deg) +
                                                  ") cannot be projected to " + name_ + ": " + e.what());
  }
  return {x, y};
}

void ProjectedCrs::Inverse(const MapPoint& p, double* lon_deg, double* lat_deg) const {
  if (utm_) return UtmToGeodetic(p, *utm_, lon_deg, lat_deg);
  double x = p.easting_m, y = p.northing_m;
  try {
    if (!Finite(x, y)) throw Error(ErrorCategory::kInvalidInput, "not finite");
    TransformTo(epsg_).Inverse(&x, &y, nullptr);
  } catch (const Error& e) {
    throw Error(ErrorCategory::kInvalidInput, "(" + std::to_string(p.easting_m) + ", " + std::to_string(p.northing_m) +
                                                  ") in " + name_ + " is out of range: " + e.what());
  }
  *lon_deg = x;
  *lat_deg = y;
}

}  // namespace satstereo
