#pragma once

// The heights a run writes: ellipsoidal (WGS 84) as they are computed, or orthometric above a geoid
// grid (PipelineConfig::vertical_datum). Fusion stays ellipsoidal; the finish converts the DSM's
// cells and the clouds' points with the undulation N, h_orthometric = h_ellipsoidal - N, sampled on
// a lattice over the grid and interpolated (the geoid is smooth over a lattice step, the error is
// bounded in tests/mvs/vertical_datum_test.cc).

#include <memory>
#include <string>

#include "satstereo/mvs/fusion.h"

namespace satstereo {

// The geoid PROJ ships as egm96_15.gtx (Debian's proj-data).
inline constexpr const char* kEgm96GridName = "egm96_15.gtx";

struct VerticalDatum {
  // "ellipsoid", "egm96" or the path of a geoid grid PROJ reads (GTX, GeoTIFF).
  std::string name = "ellipsoid";
  bool ellipsoidal() const { return name == "ellipsoid"; }
  // The output CRS: "EPSG:326zz" for ellipsoidal heights, "EPSG:326zz+5773" (EGM96 height) for egm96;
  // a grid of unknown vertical CRS keeps the horizontal CRS alone (the band says what the heights are).
  std::string Crs(const ProjectedCrs& crs) const;
  // "height above the WGS 84 ellipsoid", "height above the EGM96 geoid", "height above the geoid of FILE".
  std::string HeightDescription() const;
  // The grid file to read: PROJ's egm96_15.gtx found in its data folder for "egm96", the path
  // otherwise; "" for the ellipsoid. Throws Error(kIo) when egm96's grid is not installed.
  std::string GridPath() const;
};

// N over a fusion grid: sampled every `step` cells (and on the grid's far edges), bilinear between.
class GeoidOnGrid {
 public:
  // Throws Error(kIo) for an unreadable grid, Error(kNoOverlap) where the grid does not cover the AOI.
  GeoidOnGrid(const VerticalDatum& datum, const FusionGrid& grid, int step = 64);
  ~GeoidOnGrid();
  // N at a position in the grid's CRS (outside the grid: the nearest lattice value's cell).
  double UndulationM(double easting, double northing) const;
  // Subtracts N from every finite height of the window's DSM.
  void ToOrthometric(FusedRasters* window) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace satstereo
