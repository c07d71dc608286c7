#include "satstereo/synth/render.h"

#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "satstereo/core/error.h"
#include "satstereo/synth/visibility.h"

namespace satstereo {

namespace {

std::uint64_t Mix(std::uint64_t x) {  // splitmix64's finalizer
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t Hash(std::uint64_t seed, std::int64_t a, std::int64_t b) {
  return Mix(Mix(seed ^ static_cast<std::uint64_t>(a)) ^ static_cast<std::uint64_t>(b) * 0x632BE59BD9B4E019ull);
}

double Unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }  // [0, 1)

// Smooth value noise in [-1, 1] at a feature size of `scale` metres.
double ValueNoise(double x, double y, double scale, std::uint64_t seed) {
  const double gx = x / scale, gy = y / scale;
  const double fx = std::floor(gx), fy = std::floor(gy);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  auto smooth = [](double t) { return t * t * (3 - 2 * t); };
  const double tx = smooth(gx - fx), ty = smooth(gy - fy);
  auto v = [&](std::int64_t a, std::int64_t b) { return 2 * Unit(Hash(seed, a, b)) - 1; };
  const double top = v(ix, iy) + tx * (v(ix + 1, iy) - v(ix, iy));
  const double bottom = v(ix, iy + 1) + tx * (v(ix + 1, iy + 1) - v(ix, iy + 1));
  return top + ty * (bottom - top);
}

double Fbm(double x, double y, double scale, std::uint64_t seed) {
  return 0.55 * ValueNoise(x, y, scale, seed) + 0.3 * ValueNoise(x, y, scale / 2.3, seed + 1) +
         0.15 * ValueNoise(x, y, scale / 5.1, seed + 2);
}

double Gaussian(std::uint64_t h) {  // Box-Muller from one hash
  const double u1 = (static_cast<double>(h >> 40) + 0.5) * 0x1.0p-24;
  const double u2 = static_cast<double>(h & 0xFFFFFF) * 0x1.0p-24;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}

}  // namespace

bool RenderOptions::Check(std::string* why) const {
  if (supersampling < 1 || supersampling > 8) return *why = "supersampling must be in [1, 8]", false;
  if (!(blur_sigma_px >= 0 && blur_sigma_px <= 5)) return *why = "blur_sigma_px must be in [0, 5]", false;
  if (!(noise_scale >= 0 && noise_scale <= 100)) return *why = "noise_scale must be in [0, 100]", false;
  if (bits < 8 || bits > 16) return *why = "bits must be in [8, 16]", false;
  if (!(cars_per_hectare >= 0 && cars_per_hectare <= 1000)) return *why = "cars_per_hectare out of range", false;
  return true;
}

namespace {

void BuildLevel(const Scene& scene, int block, int* blocks_x, int* blocks_y, std::vector<float>* max) {
  *blocks_x = (scene.grid.width + block - 1) / block;
  *blocks_y = (scene.grid.height + block - 1) / block;
  const int bx_count = *blocks_x, by_count = *blocks_y;
  std::vector<float> own(static_cast<std::size_t>(bx_count) * by_count, -1e30f);
  for (int j = 0; j < scene.grid.height; ++j) {
    for (int i = 0; i < scene.grid.width; ++i) {
      float& m = own[static_cast<std::size_t>(j / block) * bx_count + i / block];
      m = std::max(m, scene.dsm(i, j));
    }
  }
  max->assign(own.size(), -1e30f);
  for (int by = 0; by < by_count; ++by) {
    for (int bx = 0; bx < bx_count; ++bx) {
      float m = -1e30f;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = bx + dx, y = by + dy;
          if (x >= 0 && y >= 0 && x < bx_count && y < by_count)
            m = std::max(m, own[static_cast<std::size_t>(y) * bx_count + x]);
        }
      }
      (*max)[static_cast<std::size_t>(by) * bx_count + bx] = m;
    }
  }
}

}  // namespace

SceneRayCaster::SceneRayCaster(const Scene& scene, const EnuToGridMap& map)
    : scene_(&scene), map_(&map), origin_h_(map(Eigen::Vector3d::Zero()).z()) {
  const int blocks[kLevels] = {64, 16, 4};
  for (int k = 0; k < kLevels; ++k) {
    levels_[k].block = blocks[k];
    BuildLevel(scene, blocks[k], &levels_[k].blocks_x, &levels_[k].blocks_y, &levels_[k].max);
  }
}

bool SceneRayCaster::Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, Eigen::Vector3d* hit,
                          double tolerance_m) const {
  const Scene& s = *scene_;
  if (!(direction.z() < 0)) return false;
  // The slab of heights the surface lives in; the ENU "up" differs from h by the Earth's curvature
  // (r^2 / 2R: 0.7 m at 3 km), inside the margin.
  const double top = s.max_height_m + 3.0 - origin_h_, bottom = s.min_height_m - 3.0 - origin_h_;
  const double s_top = (top - origin.z()) / direction.z(), s_bottom = (bottom - origin.z()) / direction.z();
  if (s_bottom <= 0) return false;
  // The map is a cubic, so the ray in the grid is exactly the cubic through four of its points.
  static const Eigen::Matrix4d kInverseVandermonde = [] {
    Eigen::Matrix4d v;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) v(i, j) = std::pow(i / 3.0, j);
    }
    return Eigen::Matrix4d(v.inverse());
  }();
  Eigen::Matrix<double, 4, 3> values;
  for (int i = 0; i < 4; ++i) {
    values.row(i) = (*map_)(origin + (s_top + (i / 3.0) * (s_bottom - s_top)) * direction).transpose();
  }
  const Eigen::Matrix<double, 4, 3> c = kInverseVandermonde * values;
  auto at = [&](double t, int d) { return c(0, d) + t * (c(1, d) + t * (c(2, d) + t * c(3, d))); };
  // Speeds for the step sizes only: over the slab the ray is straight in the grid to 1e-8, so the
  // chord's are the derivative's.
  const double chord_e = values(3, 0) - values(0, 0), chord_n = values(3, 1) - values(0, 1);
  const double horizontal = std::sqrt(chord_e * chord_e + chord_n * chord_n) / s.grid.resolution_m;  // cells per unit t
  const double vertical = std::max(1e-9, values(0, 2) - values(3, 2));  // metres down per unit t
  const double fine_step = horizontal > 0 ? 0.5 / horizontal : 1.0;
  const double w = s.grid.width - 1, h = s.grid.height - 1;
  auto f = [&](double t, double* column, double* row) {
    *column = s.grid.ColumnOf(at(t, 0));
    *row = s.grid.RowOf(at(t, 1));
    return at(t, 2) - s.SurfaceAt(*column, *row);
  };
  double t_previous = 0, t = 0;
  for (int guard = 0; guard < 1000000; ++guard) {
    double column, row;
    const double value = f(t, &column, &row);
    if (column < 0 || row < 0 || column > w || row > h) {
      // Outside the grid: no surface here. A ray may enter the grid lower down; half-cell steps.
      if (t >= 1.0) return false;
      t_previous = t;
      t = std::min(1.0, t + fine_step);
      continue;
    }
    if (value <= 0 && t == 0) return false;  // starts under the surface: outside the slab (not expected)
    if (value <= 0) {
      // Illinois regula falsi on [lo, hi], f(lo) > 0 >= f(hi): a few steps on the near-linear f.
      double lo = t_previous, hi = t, f_lo, f_hi = value, cm, rm;
      f_lo = f(lo, &cm, &rm);
      int side = 0;
      for (int k = 0; k < 100 && hi - lo > 1e-14; ++k) {
        const double mid = std::clamp(hi - f_hi * (hi - lo) / (f_hi - f_lo), lo, hi);
        const double f_mid = f(mid, &cm, &rm);
        if (std::abs(f_mid) < tolerance_m) {
          hi = mid;
          break;
        }
        if (f_mid > 0) {
          lo = mid;
          f_lo = f_mid;
          if (side == -1) f_hi *= 0.5;
          side = -1;
        } else {
          hi = mid;
          f_hi = f_mid;
          if (side == 1) f_lo *= 0.5;
          side = 1;
        }
      }
      *hit = Eigen::Vector3d(at(hi, 0), at(hi, 1), at(hi, 2));
      return true;
    }
    if (t >= 1.0) return false;
    // Half a cell at a time near the surface; where the blocks say the surface is below, as far as
    // the ray stays clear: until it leaves the block's reach or sinks to its maximum.
    double step = fine_step;
    double level = 0;
    const double reach = FreeReach(column, row, at(t, 2), &level);
    if (reach > 0) {
      step = std::max(step, std::min((at(t, 2) - level) / vertical, reach / std::max(horizontal, 1e-12)));
    }
    t_previous = t;
    t = std::min(1.0, t + step);
  }
  return false;
}

bool SceneRayCaster::Occluded(double column, double row, double h, const Eigen::Vector3d& towards) const {
  const Scene& s = *scene_;
  const double horizontal = std::hypot(towards.x(), towards.y());
  if (horizontal < 1e-9 || towards.z() <= 0) return towards.z() <= 0;
  const double res = s.grid.resolution_m;
  const double dc = towards.x() / horizontal, dr = -towards.y() / horizontal;  // rows run south
  const double rise = towards.z() / horizontal * res;                          // metres per cell
  double k = 0.5;
  while (true) {
    const double c = column + k * dc, r = row + k * dr, z = h + k * rise;
    if (z > s.max_height_m) return false;
    if (c < 0 || r < 0 || c > s.grid.width - 1 || r > s.grid.height - 1) return false;
    if (s.SurfaceAt(c, r) > z) return true;
    double level = 0;
    const double reach = FreeReach(c, r, z, &level);
    k += std::max(0.5, reach);
  }
}

namespace {

// The per-view state of the shading.
struct Shader {
  const Scene* scene;
  const ViewConditions* view;
  Eigen::Vector3d sun;                // grid frame, unit
  ImageView<const std::uint8_t> lit;  // 1 where the sun reaches the cell centre, 0 in cast shadow
  Image<std::uint8_t> cars;           // car albedo * 255 on the cells a car covers, else 0
  bool leaf_on = true;
  double summer = 1;  // 1 in July, 0 in January (northern hemisphere)

  double Albedo(int i, int j, double x, double y) const {
    const Scene& s = *scene;
    const auto m = static_cast<Material>(s.material(i, j));
    const std::uint16_t object = s.object(i, j);
    const std::uint64_t seed = 1000 + static_cast<std::uint64_t>(m);
    if (m == Material::kAsphalt && cars(i, j) != 0) return cars(i, j) / 255.0;
    const bool building = object > 0 && object < Scene::kTreeObjectBase;
    if (building && static_cast<int>(object) - 1 == s.construction_building && !view->construction_done) {
      return 0.27 + 0.08 * Fbm(x, y, 1.5, 77);  // the site: soil, formwork, machines
    }
    const double per_object = building ? Unit(Hash(91, object, 0)) : 0.5;
    switch (m) {
      case Material::kGrass:
        return (0.13 + 0.08 * (1 - summer)) * (1 + 0.25 * Fbm(x, y, 4, seed)) + 0.02 * ValueNoise(x, y, 0.6, seed + 9);
      case Material::kSoil: return 0.22 * (1 + 0.2 * Fbm(x, y, 3, seed));
      case Material::kAsphalt: return 0.085 * (1 + 0.15 * Fbm(x, y, 2, seed)) + 0.01 * ValueNoise(x, y, 0.5, seed + 5);
      case Material::kConcrete: return 0.32 * (1 + 0.12 * Fbm(x, y, 2, seed));
      case Material::kRoofGravel: return (0.2 + 0.25 * per_object) * (1 + 0.12 * Fbm(x, y, 1.5, seed + object));
      case Material::kRoofTile: return (0.12 + 0.12 * per_object) * (1 + 0.1 * ValueNoise(x, y, 0.7, seed + object));
      case Material::kRoofMetal: return (0.42 + 0.18 * per_object) * (1 + 0.04 * Fbm(x, y, 3, seed + object));
      case Material::kCanopy:
        return leaf_on ? 0.06 * (1 + 0.5 * Fbm(x, y, 1.2, seed)) : 0.14 * (1 + 0.6 * ValueNoise(x, y, 0.5, seed + 3));
      case Material::kWater: return 0.035 + view->water_glint + 0.008 * Fbm(x, y, 6, seed + view->seed);
      case Material::kGravel: return 0.25 * (1 + 0.25 * ValueNoise(x, y, 0.6, seed));
    }
    return 0.2;
  }

  // Radiance (albedo units) of the surface point (E, N, h).
  double Radiance(const Eigen::Vector3d& p) const {
    const Scene& s = *scene;
    const double column = s.grid.ColumnOf(p.x()), row = s.grid.RowOf(p.y());
    const int i = std::clamp(static_cast<int>(std::lround(column)), 0, s.grid.width - 1);
    const int j = std::clamp(static_cast<int>(std::lround(row)), 0, s.grid.height - 1);
    const double res = s.grid.resolution_m;
    const double dz_de = (s.SurfaceAt(column + 0.5, row) - s.SurfaceAt(column - 0.5, row)) / res;
    const double dz_dn = -(s.SurfaceAt(column, row + 0.5) - s.SurfaceAt(column, row - 0.5)) / res;
    const Eigen::Vector3d normal = Eigen::Vector3d(-dz_de, -dz_dn, 1).normalized();
    // The shadow map, bilinear: soft edges a cell wide.
    const double c = std::clamp(column, 0.0, s.grid.width - 1.001), r = std::clamp(row, 0.0, s.grid.height - 1.001);
    const int i0 = static_cast<int>(c), j0 = static_cast<int>(r);
    const double fx = c - i0, fy = r - j0;
    const double light = (1 - fy) * ((1 - fx) * lit(i0, j0) + fx * lit(i0 + 1, j0)) +
                         fy * ((1 - fx) * lit(i0, j0 + 1) + fx * lit(i0 + 1, j0 + 1));
    const double direct = std::max(0.0, normal.dot(sun)) * light;
    const double albedo = Albedo(i, j, p.x() - s.center_e, p.y() - s.center_n);
    return view->haze + albedo * (0.2 + 0.8 * direct);
  }
};

// Cars on the roads, drawn for this view (their seed), as a grid of colours (0: none).
Image<std::uint8_t> DrawCars(const Scene& scene, const ViewConditions& conditions, const RenderOptions& options) {
  const int gw = scene.grid.width, gh = scene.grid.height;
  Image<std::uint8_t> cars(gw, gh, 0);
  std::mt19937_64 rng(Mix(conditions.seed ^ 0xCA55));
  std::uniform_real_distribution<double> u(0, 1);
  double road_area = 0;
  for (const Footprint& r : scene.roads) road_area += 4 * r.half_length * r.half_width;
  const double visible = std::min(
      1.0, static_cast<double>(gw) * gh * scene.grid.resolution_m * scene.grid.resolution_m / std::max(road_area, 1.0));
  const int count = scene.roads.empty() ? 0 : static_cast<int>(options.cars_per_hectare * road_area * visible / 1e4);
  static const double kColours[] = {0.04, 0.08, 0.15, 0.3, 0.45, 0.6};
  for (int k = 0; k < count; ++k) {
    const Footprint& road = scene.roads[static_cast<std::size_t>(u(rng) * scene.roads.size())];
    const bool along = road.half_length >= road.half_width;
    const double lu = (2 * u(rng) - 1) * road.half_length, lv = (2 * u(rng) - 1) * road.half_width * 0.8;
    const double cs = std::cos(road.angle_rad), sn = std::sin(road.angle_rad);
    Footprint car{road.cx + cs * lu - sn * lv, road.cy + sn * lu + cs * lv, along ? 2.2 : 0.9, along ? 0.9 : 2.2,
                  road.angle_rad};
    const auto colour = static_cast<std::uint8_t>(255 * kColours[static_cast<int>(u(rng) * 6) % 6]);
    const int ci = static_cast<int>(std::lround(scene.grid.ColumnOf(scene.center_e + car.cx)));
    const int cj = static_cast<int>(std::lround(scene.grid.RowOf(scene.center_n + car.cy)));
    for (int j = cj - 6; j <= cj + 6; ++j) {
      for (int i = ci - 6; i <= ci + 6; ++i) {
        if (i < 0 || j < 0 || i >= gw || j >= gh) continue;
        if (car.Contains(scene.XOf(i), scene.YOf(j)) &&
            scene.material(i, j) == static_cast<std::uint8_t>(Material::kAsphalt)) {
          cars(i, j) = std::max<std::uint8_t>(colour, 1);
        }
      }
    }
  }
  return cars;
}

// Optics: a separable Gaussian of the radiance, in place.
void Blur(double sigma_px, Image<float>* radiance) {
  const int width = radiance->width(), height = radiance->height();
  const int r = static_cast<int>(std::ceil(3 * sigma_px));
  std::vector<double> kernel(2 * r + 1);
  double total = 0;
  for (int i = -r; i <= r; ++i) total += kernel[i + r] = std::exp(-0.5 * i * i / (sigma_px * sigma_px));
  for (double& v : kernel) v /= total;
  Image<float> tmp(width, height);
#pragma omp parallel for
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double v = 0;
      for (int i = -r; i <= r; ++i) v += kernel[i + r] * (*radiance)(std::clamp(x + i, 0, width - 1), y);
      tmp(x, y) = static_cast<float>(v);
    }
  }
#pragma omp parallel for
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double v = 0;
      for (int i = -r; i <= r; ++i) v += kernel[i + r] * tmp(x, std::clamp(y + i, 0, height - 1));
      (*radiance)(x, y) = static_cast<float>(v);
    }
  }
}

// The sensor: gain with the sun's irradiance, noise, `bits` bits.
Image<std::uint16_t> Sense(const Image<float>& radiance, const ViewConditions& conditions,
                           const RenderOptions& options) {
  const double el = conditions.sun.elevation_deg * std::numbers::pi / 180.0;
  const double irradiance = 0.4 + 0.6 * std::sin(std::max(el, 0.05));
  const double max_dn = (1 << options.bits) - 1;
  Image<std::uint16_t> image(radiance.width(), radiance.height());
#pragma omp parallel for
  for (int y = 0; y < radiance.height(); ++y) {
    for (int x = 0; x < radiance.width(); ++x) {
      const double dn = 50 + 2400 * irradiance * radiance(x, y);
      const double sigma = std::sqrt(options.noise_scale * (0.3 * dn + 4));
      const double noisy = dn + sigma * Gaussian(Hash(conditions.seed ^ 0x5E5, x, y));
      image(x, y) = static_cast<std::uint16_t>(std::clamp(std::lround(noisy), 0L, static_cast<long>(max_dn)));
    }
  }
  return image;
}

}  // namespace

RenderedView RenderView(const Scene& scene, const PushbroomCamera& camera, const EnuToGridMap& map, int width,
                        int height, const ViewConditions& conditions, const RenderOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "render options: " + why);
  if (width <= 0 || height <= 0 || static_cast<double>(width) * height > 4e8) {
    throw Error(ErrorCategory::kInvalidInput,
                "render: image size " + std::to_string(width) + " x " + std::to_string(height) + " is empty or absurd");
  }
  const SceneRayCaster caster(scene, map);
  Shader shader;
  shader.scene = &scene;
  shader.view = &conditions;
  shader.sun = SunDirectionOnGrid(map, conditions.sun);
  const bool north = scene.center_lat_deg >= 0;
  const int month = north ? conditions.month : (conditions.month + 5) % 12 + 1;
  shader.leaf_on = month >= 5 && month <= 10;
  shader.summer = 0.5 + 0.5 * std::cos(2 * std::numbers::pi * (month - 7) / 12.0);

  // Cast shadows at every cell centre.
  const int gw = scene.grid.width, gh = scene.grid.height;
  RenderedView out;
  out.sunlit = SunlitCells(scene, map, conditions.sun);
  shader.lit = out.sunlit.view();
  shader.cars = DrawCars(scene, conditions, options);

  out.labels = Image<std::uint8_t>(width, height, us3d::kUnlabeled);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.east = Image<double>(width, height, nan);
  out.north = Image<double>(width, height, nan);
  out.height = Image<double>(width, height, nan);
  Image<float> radiance(width, height, 0.0f);
  const int k = options.supersampling;
  std::int64_t missed = 0;
#pragma omp parallel for schedule(dynamic, 4) reduction(+ : missed)
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      Eigen::Vector3d origin, direction, hit;
      camera.Ray(x, y, &origin, &direction);
      if (caster.Cast(origin, direction, &hit)) {
        out.east(x, y) = hit.x();
        out.north(x, y) = hit.y();
        out.height(x, y) = hit.z();
        const int i = std::clamp(static_cast<int>(std::lround(scene.grid.ColumnOf(hit.x()))), 0, gw - 1);
        const int j = std::clamp(static_cast<int>(std::lround(scene.grid.RowOf(hit.y()))), 0, gh - 1);
        out.labels(x, y) = scene.labels(i, j);
      } else {
        ++missed;
      }
      double sum = 0;
      for (int a = 0; a < k; ++a) {
        for (int b = 0; b < k; ++b) {
          camera.Ray(x + (b + 0.5) / k - 0.5, y + (a + 0.5) / k - 0.5, &origin, &direction);
          if (caster.Cast(origin, direction, &hit, 1e-3)) sum += shader.Radiance(hit);
        }
      }
      radiance(x, y) = static_cast<float>(sum / (k * k));
    }
  }
  out.missed_pixels = missed;
  if (options.blur_sigma_px > 0) Blur(options.blur_sigma_px, &radiance);
  out.image = Sense(radiance, conditions, options);
  return out;
}

}  // namespace satstereo
