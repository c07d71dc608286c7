#include "satstereo/synth/visibility.h"

#include <cmath>
#include <numbers>

#include "satstereo/synth/render.h"

namespace satstereo {

Image<std::uint8_t> VisibleCells(const Scene& scene, const PushbroomCamera& camera, const EnuToGridMap& map, int width,
                                 int height) {
  const SceneRayCaster caster(scene, map);
  const SceneGrid& grid = scene.grid;
  Image<std::uint8_t> visible(grid.width, grid.height, 0);
#pragma omp parallel for schedule(dynamic, 8)
  for (int j = 0; j < grid.height; ++j) {
    for (int i = 0; i < grid.width; ++i) {
      const double h = scene.dsm(i, j);
      const Eigen::Vector3d enu = map.Inverse(Eigen::Vector3d(grid.CellE(i), grid.CellN(j), h));
      const ImagePoint p = camera.Project(enu);
      if (!(p.col >= -0.5 && p.row >= -0.5 && p.col < width - 0.5 && p.row < height - 0.5)) continue;
      Eigen::Vector3d origin, direction;
      camera.Ray(p.col, p.row, &origin, &direction);
      // Started 5 cm above the surface, as the shadows are: the cell's own bilinear patch does not
      // hide it.
      visible(i, j) = caster.Occluded(i, j, h + 0.05, map.MapDirection(-direction)) ? 0 : 1;
    }
  }
  return visible;
}

Eigen::Vector3d SunDirectionOnGrid(const EnuToGridMap& map, const SunAngles& sun) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  const double az = sun.azimuth_deg * kDeg, el = sun.elevation_deg * kDeg;
  return map.MapDirection(Eigen::Vector3d(std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)))
      .normalized();
}

Image<std::uint8_t> SunlitCells(const Scene& scene, const EnuToGridMap& map, const SunAngles& sun) {
  const SceneRayCaster caster(scene, map);
  const Eigen::Vector3d towards = SunDirectionOnGrid(map, sun);
  Image<std::uint8_t> lit(scene.grid.width, scene.grid.height, 1);
#pragma omp parallel for schedule(dynamic, 8)
  for (int j = 0; j < scene.grid.height; ++j) {
    for (int i = 0; i < scene.grid.width; ++i) {
      lit(i, j) = caster.Occluded(i, j, scene.dsm(i, j) + 0.05, towards) ? 0 : 1;
    }
  }
  return lit;
}

}  // namespace satstereo
