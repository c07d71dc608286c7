#include "satstereo/synth/scene.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "satstereo/core/error.h"

namespace satstereo {

void Footprint::Local(double x, double y, double* u, double* v) const {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  const double dx = x - cx, dy = y - cy;
  *u = c * dx + s * dy;
  *v = -s * dx + c * dy;
}

bool Footprint::Contains(double x, double y) const {
  double u, v;
  Local(x, y, &u, &v);
  return std::abs(u) <= half_length && std::abs(v) <= half_width;
}

Scene UnbuiltScene(const Scene& scene) {
  Scene unbuilt;
  unbuilt.grid = scene.grid;
  unbuilt.center_lon_deg = scene.center_lon_deg;
  unbuilt.center_lat_deg = scene.center_lat_deg;
  unbuilt.center_e = scene.center_e;
  unbuilt.center_n = scene.center_n;
  unbuilt.dsm = scene.dsm.Clone();
  unbuilt.dtm = scene.dtm.Clone();
  unbuilt.labels = scene.labels.Clone();
  unbuilt.material = scene.material.Clone();
  unbuilt.object = scene.object.Clone();
  unbuilt.buildings = scene.buildings;
  unbuilt.trees = scene.trees;
  unbuilt.roads = scene.roads;
  unbuilt.construction_building = scene.construction_building;
  unbuilt.min_height_m = scene.min_height_m;
  unbuilt.max_height_m = scene.max_height_m;
  if (scene.construction_building < 0) return unbuilt;
  const auto site = static_cast<std::uint16_t>(scene.construction_building + 1);
  for (int j = 0; j < scene.grid.height; ++j) {
    for (int i = 0; i < scene.grid.width; ++i) {
      if (scene.object(i, j) != site) continue;
      unbuilt.dsm(i, j) = scene.dtm(i, j);
      unbuilt.labels(i, j) = us3d::kGround;
      unbuilt.material(i, j) = static_cast<std::uint8_t>(Material::kSoil);
    }
  }
  return unbuilt;
}

void Scene::UpdateHeightRange() {
  min_height_m = dsm(0, 0);
  max_height_m = dsm(0, 0);
  for (int j = 0; j < grid.height; ++j) {
    for (int i = 0; i < grid.width; ++i) {
      min_height_m = std::min(min_height_m, dsm(i, j));
      max_height_m = std::max(max_height_m, dsm(i, j));
    }
  }
}

Scene MakeFlatScene(double center_lon_deg, double center_lat_deg, double size_x_m, double size_y_m, double resolution_m,
                    double ground_h_m) {
  if (!(resolution_m > 0.01) || !(size_x_m >= 8 * resolution_m) || !(size_y_m >= 8 * resolution_m) ||
      size_x_m / resolution_m > 40000 || size_y_m / resolution_m > 40000) {
    throw Error(ErrorCategory::kInvalidInput, "synthetic scene: size " + std::to_string(size_x_m) + " x " +
                                                  std::to_string(size_y_m) + " m at " + std::to_string(resolution_m) +
                                                  " m is empty or absurd");
  }
  Scene scene;
  scene.center_lon_deg = center_lon_deg;
  scene.center_lat_deg = center_lat_deg;
  scene.grid.zone = UtmZoneOf(center_lon_deg, center_lat_deg);
  const MapPoint c = GeodeticToUtm(center_lon_deg, center_lat_deg, scene.grid.zone);
  scene.grid.resolution_m = resolution_m;
  scene.grid.width = static_cast<int>(std::lround(size_x_m / resolution_m));
  scene.grid.height = static_cast<int>(std::lround(size_y_m / resolution_m));
  // Origin on a multiple of the resolution; the centre is the middle of the grid.
  scene.grid.origin_e = std::round((c.easting_m - 0.5 * size_x_m) / resolution_m) * resolution_m;
  scene.grid.origin_n = std::round((c.northing_m + 0.5 * size_y_m) / resolution_m) * resolution_m;
  scene.center_e = scene.grid.origin_e + 0.5 * scene.grid.width * resolution_m;
  scene.center_n = scene.grid.origin_n - 0.5 * scene.grid.height * resolution_m;
  UtmToGeodetic({scene.center_e, scene.center_n}, scene.grid.zone, &scene.center_lon_deg, &scene.center_lat_deg);
  const int w = scene.grid.width, h = scene.grid.height;
  scene.dsm = Image<float>(w, h, static_cast<float>(ground_h_m));
  scene.dtm = Image<float>(w, h, static_cast<float>(ground_h_m));
  scene.labels = Image<std::uint8_t>(w, h, us3d::kGround);
  scene.material = Image<std::uint8_t>(w, h, static_cast<std::uint8_t>(Material::kGrass));
  scene.object = Image<std::uint16_t>(w, h, 0);
  scene.UpdateHeightRange();
  return scene;
}

namespace {

// Calls f(i, j, x, y) for the cells whose centre lies in the axis-aligned box of a footprint grown by
// `margin` metres.
template <class F>
void ForCellsNear(const Scene& s, const Footprint& f, double margin, F f_cell) {
  const double reach = std::hypot(f.half_length, f.half_width) + margin;
  const double res = s.grid.resolution_m;
  const int i0 = std::max(0, static_cast<int>(std::floor(s.grid.ColumnOf(s.center_e + f.cx - reach))));
  const int i1 = std::min(s.grid.width - 1, static_cast<int>(std::ceil(s.grid.ColumnOf(s.center_e + f.cx + reach))));
  const int j0 = std::max(0, static_cast<int>(std::floor(s.grid.RowOf(s.center_n + f.cy + reach))));
  const int j1 = std::min(s.grid.height - 1, static_cast<int>(std::ceil(s.grid.RowOf(s.center_n + f.cy - reach))));
  (void)res;
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) f_cell(i, j, s.XOf(i), s.YOf(j));
  }
}

bool IsGroundLabel(std::uint8_t label) { return label == us3d::kGround || label == us3d::kUnlabeled; }

}  // namespace

void AddGroundSlope(Scene* s, double slope_x, double slope_y) {
  for (int j = 0; j < s->grid.height; ++j) {
    for (int i = 0; i < s->grid.width; ++i) {
      const float dh = static_cast<float>(slope_x * s->XOf(i) + slope_y * s->YOf(j));
      s->dtm(i, j) += dh;
      s->dsm(i, j) += dh;
    }
  }
  s->UpdateHeightRange();
}

void AddBuilding(Scene* s, const Building& b) {
  const Footprint& f = b.footprint;
  const double ci = s->grid.ColumnOf(s->center_e + f.cx), cj = s->grid.RowOf(s->center_n + f.cy);
  // A flat base: the ground at the footprint centre.
  const double base = s->dtm(std::clamp(static_cast<int>(std::lround(ci)), 0, s->grid.width - 1),
                             std::clamp(static_cast<int>(std::lround(cj)), 0, s->grid.height - 1));
  const auto id = static_cast<std::uint16_t>(s->buildings.size() + 1);
  ForCellsNear(*s, f, 0.0, [&](int i, int j, double x, double y) {
    double u, v;
    f.Local(x, y, &u, &v);
    const double au = std::abs(u), av = std::abs(v);
    if (au > f.half_length || av > f.half_width) return;
    double roof = 0.0;
    switch (b.roof) {
      case RoofShape::kFlat: break;
      case RoofShape::kGabled: roof = b.roof_rise_m * (1.0 - av / f.half_width); break;
      case RoofShape::kHipped:
        roof = b.roof_rise_m * std::max(0.0, std::min(1.0 - av / f.half_width, (f.half_length - au) / f.half_width));
        break;
      case RoofShape::kCourtyard:
        if (au < f.half_length - b.courtyard_ring_m && av < f.half_width - b.courtyard_ring_m) {
          s->material(i, j) = static_cast<std::uint8_t>(Material::kConcrete);
          return;  // the open court: ground
        }
        break;
    }
    const auto top = static_cast<float>(base + b.height_m + roof);
    if (top <= s->dsm(i, j) && s->labels(i, j) == us3d::kBuilding) return;  // a taller neighbour wins
    s->dsm(i, j) = std::max(top, s->dtm(i, j));
    s->max_height_m = std::max(s->max_height_m, s->dsm(i, j));
    s->labels(i, j) = us3d::kBuilding;
    s->material(i, j) = static_cast<std::uint8_t>(b.material);
    s->object(i, j) = id;
  });
  s->buildings.push_back(b);
}

void AddTree(Scene* s, const Tree& t) {
  const auto id = static_cast<std::uint16_t>(Scene::kTreeObjectBase + s->trees.size() + 1);
  Footprint f{t.x, t.y, t.radius_m, t.radius_m, 0};
  ForCellsNear(*s, f, 0.0, [&](int i, int j, double x, double y) {
    const double r = std::hypot(x - t.x, y - t.y) / t.radius_m;
    if (r > 1.0 || !IsGroundLabel(s->labels(i, j))) return;
    // A crown seen from above: a cap whose rim is at 60 % of the top (the crown's widest point).
    const auto top = static_cast<float>(s->dtm(i, j) + t.height_m * (0.6 + 0.4 * std::sqrt(1.0 - r * r)));
    if (top <= s->dsm(i, j)) return;
    s->dsm(i, j) = top;
    s->max_height_m = std::max(s->max_height_m, top);
    s->labels(i, j) = us3d::kHighVegetation;
    s->material(i, j) = static_cast<std::uint8_t>(Material::kCanopy);
    s->object(i, j) = id;
  });
  s->trees.push_back(t);
}

void AddRoad(Scene* s, const Footprint& road) {
  ForCellsNear(*s, road, 0.0, [&](int i, int j, double x, double y) {
    if (!road.Contains(x, y) || s->labels(i, j) != us3d::kGround) return;
    s->material(i, j) = static_cast<std::uint8_t>(Material::kAsphalt);
  });
  s->roads.push_back(road);
}

void AddRiver(Scene* s, double y0, double angle, double half_width, double amplitude, double wavelength) {
  const double c = std::cos(angle), sn = std::sin(angle);
  auto inside = [&](double x, double y) {
    const double u = c * x + sn * y, v = -sn * x + c * y;
    return std::abs(v - (y0 + amplitude * std::sin(2.0 * std::numbers::pi * u / wavelength))) <= half_width;
  };
  float level = 1e30f;
  for (int j = 0; j < s->grid.height; ++j) {
    for (int i = 0; i < s->grid.width; ++i) {
      if (inside(s->XOf(i), s->YOf(j))) level = std::min(level, s->dtm(i, j));
    }
  }
  if (level > 1e29f) return;  // the band misses the scene
  level -= 1.0f;
  for (int j = 0; j < s->grid.height; ++j) {
    for (int i = 0; i < s->grid.width; ++i) {
      if (!inside(s->XOf(i), s->YOf(j))) continue;
      s->dsm(i, j) = s->dtm(i, j) = level;
      s->labels(i, j) = us3d::kWater;
      s->material(i, j) = static_cast<std::uint8_t>(Material::kWater);
      s->object(i, j) = 0;
    }
  }
  s->UpdateHeightRange();
}

void AddBridge(Scene* s, const Footprint& deck, double clearance_m) {
  // The deck spans the water under it, at the water level plus the clearance.
  float level = 1e30f;
  ForCellsNear(*s, deck, 0.0, [&](int i, int j, double x, double y) {
    if (deck.Contains(x, y) && s->labels(i, j) == us3d::kWater) level = std::min(level, s->dtm(i, j));
  });
  if (level > 1e29f) return;
  ForCellsNear(*s, deck, 0.0, [&](int i, int j, double x, double y) {
    if (!deck.Contains(x, y)) return;
    const auto top = static_cast<float>(level + clearance_m);
    if (s->labels(i, j) == us3d::kWater || s->dsm(i, j) < top) {
      s->dsm(i, j) = std::max(top, s->dsm(i, j));
      s->labels(i, j) = us3d::kBridge;
      s->material(i, j) = static_cast<std::uint8_t>(Material::kAsphalt);
      s->object(i, j) = 0;
    }
  });
  s->UpdateHeightRange();
}

void AddUnlabeledArea(Scene* s, const Footprint& area) {
  ForCellsNear(*s, area, 0.0, [&](int i, int j, double x, double y) {
    if (!area.Contains(x, y) || s->labels(i, j) != us3d::kGround) return;
    s->labels(i, j) = us3d::kUnlabeled;
    s->material(i, j) = static_cast<std::uint8_t>(Material::kGravel);
  });
}

bool CityOptions::Check(std::string* why) const {
  if (!(size_x_m >= 60 && size_y_m >= 60)) return *why = "the city needs at least 60 x 60 m", false;
  if (!(resolution_m >= 0.1 && resolution_m <= 5)) return *why = "resolution must be in [0.1, 5] m", false;
  if (!(max_building_m >= 3 && max_building_m <= 300)) return *why = "max_building_m must be in [3, 300]", false;
  if (!(tree_density >= 0 && tree_density <= 10)) return *why = "tree_density must be in [0, 10]", false;
  if (!(std::abs(center_lat_deg) < 80)) return *why = "latitude must be within +-80 degrees (UTM)", false;
  return true;
}

namespace {

// The city's random draws, in the order GenerateCity makes them (the same seed, the same bytes).
using Draw = std::function<double(double, double)>;

// Terrain: a gentle tilt and two long undulations (a few metres over hundreds of metres).
void AddTerrain(Scene* s, const Draw& uniform) {
  const double tilt_x = uniform(-0.01, 0.01), tilt_y = uniform(-0.01, 0.01);
  const double a1 = uniform(1.0, 3.0), l1 = uniform(250, 500), p1 = uniform(0, 6.283);
  const double a2 = uniform(0.5, 1.5), l2 = uniform(120, 260), p2 = uniform(0, 6.283);
  for (int j = 0; j < s->grid.height; ++j) {
    for (int i = 0; i < s->grid.width; ++i) {
      const double x = s->XOf(i), y = s->YOf(j);
      const double h = tilt_x * x + tilt_y * y + a1 * std::sin(2 * std::numbers::pi * x / l1 + p1) +
                       a2 * std::sin(2 * std::numbers::pi * (0.6 * x + 0.8 * y) / l2 + p2);
      s->dtm(i, j) += static_cast<float>(h);
      s->dsm(i, j) = s->dtm(i, j);
    }
  }
}

// A rotated street grid: street u = k spacing_u + offset_u runs along v, and likewise.
struct StreetGrid {
  double angle = 0, spacing_u = 0, spacing_v = 0, road_half = 0, half_diag = 0, offset_u = 0, offset_v = 0;
  int nu = 0, nv = 0;
  void ToXy(double u, double v, double* x, double* y) const {
    const double c = std::cos(angle), sn = std::sin(angle);
    *x = c * u - sn * v;
    *y = sn * u + c * v;
  }
};

StreetGrid AddStreets(Scene* s, const CityOptions& o, const Draw& uniform) {
  StreetGrid g;
  g.angle = uniform(0.0, 0.5);
  g.spacing_u = uniform(70, 110);
  g.spacing_v = uniform(70, 110);
  g.road_half = uniform(5, 7);
  g.half_diag = 0.5 * std::hypot(o.size_x_m, o.size_y_m);
  g.offset_u = uniform(0, g.spacing_u);
  g.offset_v = uniform(0, g.spacing_v);
  g.nu = static_cast<int>(g.half_diag / g.spacing_u) + 2;
  g.nv = static_cast<int>(g.half_diag / g.spacing_v) + 2;
  for (int k = -g.nu; k <= g.nu; ++k) {  // streets along v, at u = k * spacing_u
    double x, y;
    g.ToXy(k * g.spacing_u + g.offset_u, 0, &x, &y);
    AddRoad(s, Footprint{x, y, g.road_half, g.half_diag, g.angle});
  }
  for (int k = -g.nv; k <= g.nv; ++k) {  // streets along u
    double x, y;
    g.ToXy(0, k * g.spacing_v + g.offset_v, &x, &y);
    AddRoad(s, Footprint{x, y, g.half_diag, g.road_half, g.angle});
  }
  return g;
}

// The river, off centre, across the street grid; a street crossing it becomes a bridge.
void AddRiverAndBridge(Scene* s, const CityOptions& o, const StreetGrid& g, const Draw& uniform) {
  const double river_y = uniform(0.2, 0.35) * o.size_y_m * (uniform(0, 1) < 0.5 ? -1 : 1);
  const double river_half = uniform(12, 20);
  const double river_angle = g.angle + uniform(-0.3, 0.3);
  if (!o.river) return;
  const double amplitude = uniform(5, 15);
  AddRiver(s, river_y, river_angle, river_half, amplitude, uniform(200, 400));
  // The street u = offset_u crosses the river's mean centre line v_river = river_y at street
  // coordinate v; the deck runs along the street and spans the meander.
  const double cross = std::cos(g.angle - river_angle);
  const double v = (river_y - g.offset_u * std::sin(g.angle - river_angle)) / cross;
  double x, y;
  g.ToXy(g.offset_u, v, &x, &y);
  const double half_span = (river_half + amplitude) / std::abs(cross) + 15;
  AddBridge(s, Footprint{x, y, half_span, g.road_half - 1, g.angle + std::numbers::pi / 2}, uniform(5, 8));
}

// A building on the lot [uu0, uu1] x [vv0, vv1] of street coordinates: its height and roof drawn.
Building DrawBuilding(const CityOptions& o, const StreetGrid& g, double uu0, double uu1, double vv0, double vv1,
                      const Draw& uniform) {
  Building building;
  double x, y;
  g.ToXy(0.5 * (uu0 + uu1), 0.5 * (vv0 + vv1), &x, &y);
  const double hu = 0.5 * (uu1 - uu0), hv = 0.5 * (vv1 - vv0);
  building.footprint =
      hu >= hv ? Footprint{x, y, hu, hv, g.angle} : Footprint{x, y, hv, hu, g.angle + std::numbers::pi / 2};
  const double top = o.max_building_m;
  const double tall = uniform(0, 1);
  building.height_m = tall < 0.7    ? uniform(3, std::min(15.0, top))
                      : tall < 0.95 ? uniform(std::min(15.0, top), std::min(40.0, top))
                                    : uniform(std::min(40.0, top), top);
  const double r = uniform(0, 1);
  const double small_side = building.footprint.half_width;
  if (building.height_m < 15 && r < 0.35) {
    building.roof = RoofShape::kGabled;
    building.roof_rise_m = std::min(uniform(2, 5), small_side);
    building.material = Material::kRoofTile;
  } else if (building.height_m < 15 && r < 0.6) {
    building.roof = RoofShape::kHipped;
    building.roof_rise_m = std::min(uniform(2, 4), small_side);
    building.material = uniform(0, 1) < 0.5 ? Material::kRoofTile : Material::kRoofMetal;
  } else if (small_side > 12 && r < 0.8) {
    building.roof = RoofShape::kCourtyard;
    building.courtyard_ring_m = uniform(5, std::min(9.0, small_side - 3));
    building.material = Material::kRoofGravel;
  } else {
    building.material = uniform(0, 1) < 0.8 ? Material::kRoofGravel : Material::kRoofMetal;
  }
  return building;
}

// Blocks: lots with buildings, yards with trees; one block is an unlabeled yard.
void AddBlocks(Scene* s, const CityOptions& o, const StreetGrid& g, const Draw& uniform) {
  const int yard_u = static_cast<int>(uniform(-1.5, 1.5)), yard_v = static_cast<int>(uniform(-1.5, 1.5));
  for (int bu = -g.nu; bu < g.nu; ++bu) {
    for (int bv = -g.nv; bv < g.nv; ++bv) {
      const double u0 = bu * g.spacing_u + g.offset_u + g.road_half + 3;
      const double u1 = (bu + 1) * g.spacing_u + g.offset_u - g.road_half - 3;
      const double v0 = bv * g.spacing_v + g.offset_v + g.road_half + 3;
      const double v1 = (bv + 1) * g.spacing_v + g.offset_v - g.road_half - 3;
      double bx, by;
      g.ToXy(0.5 * (u0 + u1), 0.5 * (v0 + v1), &bx, &by);
      if (std::abs(bx) > 0.5 * o.size_x_m + g.spacing_u || std::abs(by) > 0.5 * o.size_y_m + g.spacing_v) continue;
      if (bu == yard_u && bv == yard_v) {
        AddUnlabeledArea(s, Footprint{bx, by, 0.5 * (u1 - u0), 0.5 * (v1 - v0), g.angle});
        continue;
      }
      const int lots_u = 1 + static_cast<int>(uniform(0, 3)), lots_v = 1 + static_cast<int>(uniform(0, 2.5));
      const double lu = (u1 - u0) / lots_u, lv = (v1 - v0) / lots_v;
      for (int a = 0; a < lots_u; ++a) {
        for (int b = 0; b < lots_v; ++b) {
          if (uniform(0, 1) > 0.8) continue;  // an empty lot
          // Setbacks of 0 make neighbours adjacent.
          const double su0 = uniform(0, 1) < 0.3 ? 0 : uniform(1, 6), su1 = uniform(0, 1) < 0.3 ? 0 : uniform(1, 6);
          const double sv0 = uniform(1, 6), sv1 = uniform(1, 6);
          const double uu0 = u0 + a * lu + su0, uu1 = u0 + (a + 1) * lu - su1;
          const double vv0 = v0 + b * lv + sv0, vv1 = v0 + (b + 1) * lv - sv1;
          if (uu1 - uu0 < 6 || vv1 - vv0 < 6) continue;
          AddBuilding(s, DrawBuilding(o, g, uu0, uu1, vv0, vv1, uniform));
        }
      }
    }
  }
}

// Trees on open ground: crowns 3 - 25 m high.
void AddTrees(Scene* s, const CityOptions& o, const Draw& uniform) {
  const double area = o.size_x_m * o.size_y_m;
  const int tree_count = static_cast<int>(o.tree_density * area / 400.0);
  for (int k = 0; k < tree_count; ++k) {
    Tree t;
    t.x = uniform(-0.5, 0.5) * o.size_x_m;
    t.y = uniform(-0.5, 0.5) * o.size_y_m;
    const int i = std::clamp(static_cast<int>(s->grid.ColumnOf(s->center_e + t.x)), 0, s->grid.width - 1);
    const int j = std::clamp(static_cast<int>(s->grid.RowOf(s->center_n + t.y)), 0, s->grid.height - 1);
    if (s->labels(i, j) != us3d::kGround || s->material(i, j) == static_cast<std::uint8_t>(Material::kAsphalt))
      continue;
    t.height_m = uniform(3, 25);
    t.radius_m = std::clamp(t.height_m * uniform(0.2, 0.4), 1.5, 8.0);
    AddTree(s, t);
  }
}

}  // namespace

Scene GenerateCity(const CityOptions& o, std::uint64_t seed) {
  std::string why;
  if (!o.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "city options: " + why);
  std::mt19937_64 rng(seed);
  const Draw uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  Scene s = MakeFlatScene(o.center_lon_deg, o.center_lat_deg, o.size_x_m, o.size_y_m, o.resolution_m, o.ground_h_m);
  AddTerrain(&s, uniform);
  const StreetGrid streets = AddStreets(&s, o, uniform);
  AddRiverAndBridge(&s, o, streets, uniform);
  AddBlocks(&s, o, streets, uniform);
  AddTrees(&s, o, uniform);
  // The construction site: a mid-rise building, chosen among those not adjacent to the grid edge.
  for (int k = 0; k < static_cast<int>(s.buildings.size()); ++k) {
    const Building& b = s.buildings[k];
    if (b.height_m > 8 && std::abs(b.footprint.cx) < 0.3 * o.size_x_m && std::abs(b.footprint.cy) < 0.3 * o.size_y_m) {
      s.construction_building = k;
      break;
    }
  }
  s.UpdateHeightRange();
  return s;
}

}  // namespace satstereo
