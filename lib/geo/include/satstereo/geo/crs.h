#pragma once

#include <memory>
#include <string>

namespace satstereo {

enum class WktVersion {
  kWkt2_2019,
  kWkt1,  // OGC 01-009 as GDAL writes it, on one line: what LAS 1.4's WKT record holds
};

// The WKT of a CRS given by its EPSG code, from PROJ's database.
// Throws Error(kInvalidInput) for an unknown code.
std::string CrsWktFromEpsg(int epsg, WktVersion version = WktVersion::kWkt2_2019);
// The same for any CRS PROJ accepts ("EPSG:32631+5773": compound). Throws Error(kInvalidInput).
std::string CrsWkt(const std::string& crs, WktVersion version = WktVersion::kWkt2_2019);

// A horizontal CRS (EPSG:326zz, any CRS PROJ knows) with WGS 84 ellipsoidal heights, as WKT1 can say it:
// a COMPD_CS whose VERT_CS has the ellipsoidal datum type 2002 (GDAL and PROJ read it as the 3-D CRS;
// WKT1 has no 3-D projected CRS). For LAS files, whose readers expect WKT1.
std::string CrsWkt1WithEllipsoidalHeights(const std::string& horizontal_crs);

// A coordinate operation between two CRSs (PROJ proj_create_crs_to_crs), with traditional GIS axis
// order on both sides: (lon, lat) or (easting, northing). Each object owns its PROJ context: use one
// per thread.
class CrsTransform {
 public:
  // Each CRS is anything PROJ accepts: "EPSG:32631", a WKT, a PROJ string. Throws Error(kInvalidInput)
  // naming the CRS when PROJ cannot build the operation.
  CrsTransform(const std::string& source_crs, const std::string& target_crs);
  ~CrsTransform();
  CrsTransform(const CrsTransform&) = delete;
  CrsTransform& operator=(const CrsTransform&) = delete;

  // Transforms (x, y, z) in place. Throws Error(kNumericalFailure) when the point cannot be transformed.
  void Forward(double* x, double* y, double* z) const;
  void Inverse(double* x, double* y, double* z) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace satstereo
