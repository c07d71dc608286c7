#pragma once

// A synthetic scene on a UTM grid: the exact ground truth (DSM, DTM, labels) that every synthetic
// view is rendered from. The surface of the scene IS the bilinear interpolation of the DSM between
// cell centres; rendering, ray casting and the ground truth all use that one definition.

#include <cstdint>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/geo/utm.h"

namespace satstereo {

// US3D label codes (docs/architecture.md, Conventions).
namespace us3d {
inline constexpr std::uint8_t kGround = 2, kHighVegetation = 5, kBuilding = 6, kWater = 9, kBridge = 17,
                              kUnlabeled = 65;
}

// What a surface is made of: drives the albedo and its texture in the renderer.
enum class Material : std::uint8_t {
  kGrass,
  kSoil,
  kAsphalt,
  kConcrete,
  kRoofGravel,  // flat roofs
  kRoofTile,    // pitched roofs
  kRoofMetal,
  kCanopy,
  kWater,
  kGravel,
};

// Grid: cell (i, j) has its centre at easting origin_e + (i + 0.5) * resolution and northing
// origin_n - (j + 0.5) * resolution (north up, the GDAL geotransform of the GeoTIFFs).
struct SceneGrid {
  UtmZone zone;
  double origin_e = 0.0, origin_n = 0.0;
  double resolution_m = 0.5;
  int width = 0, height = 0;
  double CellE(double i) const { return origin_e + (i + 0.5) * resolution_m; }
  double CellN(double j) const { return origin_n - (j + 0.5) * resolution_m; }
  // Continuous cell coordinates of a point (cell centres at integers).
  double ColumnOf(double e) const { return (e - origin_e) / resolution_m - 0.5; }
  double RowOf(double n) const { return (origin_n - n) / resolution_m - 0.5; }
};

// An oriented rectangle in scene metres (x east, y north of the scene centre): centre, half sizes
// along its own axes, and the angle of its length axis from east, counter-clockwise.
struct Footprint {
  double cx = 0, cy = 0;
  double half_length = 5, half_width = 5;
  double angle_rad = 0;
  // Local coordinates (u along the length, v along the width) of a point.
  void Local(double x, double y, double* u, double* v) const;
  bool Contains(double x, double y) const;
};

enum class RoofShape { kFlat, kGabled, kHipped, kCourtyard };

struct Building {
  Footprint footprint;
  double height_m = 10;  // eaves above the ground at the footprint centre
  RoofShape roof = RoofShape::kFlat;
  double roof_rise_m = 0;       // ridge above the eaves (gabled, hipped)
  double courtyard_ring_m = 0;  // wing depth of a courtyard building
  Material material = Material::kRoofGravel;
};

struct Tree {
  double x = 0, y = 0;
  double radius_m = 4;
  double height_m = 10;  // crown top above the ground
};

struct Scene {
  SceneGrid grid;
  double center_lon_deg = 0, center_lat_deg = 0;  // the scene centre, origin of the scene metres
  double center_e = 0, center_n = 0;
  Image<float> dsm, dtm;         // ellipsoidal heights, metres
  Image<std::uint8_t> labels;    // US3D codes
  Image<std::uint8_t> material;  // Material
  Image<std::uint16_t> object;   // building index + 1, tree index + 1 + kTreeObjectBase, or 0
  std::vector<Building> buildings;
  std::vector<Tree> trees;
  std::vector<Footprint> roads;
  int construction_building = -1;  // a building that renders as a construction site before a date
  float min_height_m = 0, max_height_m = 0;

  static constexpr std::uint16_t kTreeObjectBase = 30000;
  // Scene metres (x east, y north of the centre) of a cell centre.
  double XOf(int i) const { return grid.CellE(i) - center_e; }
  double YOf(int j) const { return grid.CellN(j) - center_n; }
  // The surface height at continuous cell coordinates (bilinear between cell centres, clamped).
  double SurfaceAt(double column, double row) const {
    const double c = column < 0 ? 0 : (column > grid.width - 1 ? grid.width - 1 : column);
    const double r = row < 0 ? 0 : (row > grid.height - 1 ? grid.height - 1 : row);
    int i = static_cast<int>(c), j = static_cast<int>(r);
    i = i > grid.width - 2 ? grid.width - 2 : i;
    j = j > grid.height - 2 ? grid.height - 2 : j;
    const double fx = c - i, fy = r - j;
    const float* top_row = dsm.row(j) + i;
    const float* bottom_row = top_row + dsm.stride();
    const double top = top_row[0] + fx * (top_row[1] - top_row[0]);
    const double bottom = bottom_row[0] + fx * (bottom_row[1] - bottom_row[0]);
    return top + fy * (bottom - top);
  }
  void UpdateHeightRange();
};

// The scene before its construction site was built: the site's cells at the ground's height, soil,
// labelled ground (they keep the building's object, which the renderer textures as a site). The
// scene itself when it has no site.
Scene UnbuiltScene(const Scene& scene);

// An empty scene: `size_x_m` x `size_y_m` around (lon, lat), cells of `resolution_m` with the origin
// on a multiple of it, ground at `ground_h_m` (ellipsoidal) labelled ground and grass.
Scene MakeFlatScene(double center_lon_deg, double center_lat_deg, double size_x_m, double size_y_m, double resolution_m,
                    double ground_h_m);

// Scene edits (scene metres; heights above the local ground). Each keeps DSM, DTM, labels and
// materials consistent and records the object.
void AddGroundSlope(Scene* scene, double slope_x, double slope_y);  // dh/dx, dh/dy added to the ground
void AddBuilding(Scene* scene, const Building& building);
void AddTree(Scene* scene, const Tree& tree);
void AddRoad(Scene* scene, const Footprint& road);
// Water where the centre line y = y0 + amplitude * sin(2 pi x / wavelength) (rotated by angle) is
// within half_width; the surface is flat at the lowest ground of the band minus 1 m.
void AddRiver(Scene* scene, double y0, double angle_rad, double half_width_m, double amplitude_m, double wavelength_m);
// A bridge deck (label 17) over `deck`, `clearance_m` above the water level.
void AddBridge(Scene* scene, const Footprint& deck, double clearance_m);
void AddUnlabeledArea(Scene* scene, const Footprint& area);

struct CityOptions {
  double size_x_m = 300, size_y_m = 300;  // the whole grid (the AOI plus its margin)
  double resolution_m = 0.5;
  double center_lon_deg = -81.6557, center_lat_deg = 30.3322;  // Jacksonville, FL (a US3D city)
  double ground_h_m = -10.0;  // ellipsoidal: the geoid is about 28 m below the ellipsoid there
  double max_building_m = 80;
  double tree_density = 1.0;  // relative
  bool river = true;
  bool Check(std::string* why) const;
};

// A US3D-like city block pattern: undulating terrain, a rotated street grid, buildings of every roof
// shape (3 m to max_building_m, some adjacent), trees, a river with a bridge, an unlabeled yard, and
// one building under construction. Deterministic for a seed.
Scene GenerateCity(const CityOptions& options, std::uint64_t seed);

}  // namespace satstereo
