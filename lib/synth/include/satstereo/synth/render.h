#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/synth/ground_map.h"
#include "satstereo/synth/pushbroom_camera.h"
#include "satstereo/synth/scene.h"
#include "satstereo/synth/solar_position.h"

namespace satstereo {

// What changes from one acquisition to another besides the geometry.
struct ViewConditions {
  SunAngles sun;
  int month = 6;                  // 1..12: the season (northern hemisphere: leaves on May - October)
  bool construction_done = true;  // the construction site shows its finished roof
  std::uint64_t seed = 1;         // transient objects (cars) and sensor noise of this view
  double haze = 0.02;             // path radiance, in albedo units
  double water_glint = 0.0;       // extra water brightness (wind, sun glint)
};

struct RenderOptions {
  int supersampling = 2;         // rays per pixel side for the radiance (the ground truth uses the centre ray)
  double blur_sigma_px = 0.5;    // Gaussian point spread of the optics and detector
  double noise_scale = 1.0;      // sensor noise: sigma^2 = noise_scale * (0.3 * DN + 4)
  int bits = 11;                 // quantization: values in [0, 2^bits - 1]
  double cars_per_hectare = 25;  // transient cars parked or driving on the roads, drawn per view
  bool Check(std::string* why) const;
};

struct RenderedView {
  Image<std::uint16_t> image;
  Image<std::uint8_t> labels;         // US3D code of the surface each pixel's centre sees (65 where none)
  Image<double> east, north, height;  // that surface point: UTM and ellipsoidal height (NaN where none)
  Image<std::uint8_t> sunlit;         // on the scene's grid: 1 where the sun reaches the cell (SunlitCells)
  std::int64_t missed_pixels = 0;     // pixels whose centre ray leaves the scene grid
};

// Ray casts the scene through the camera for a width x height image: Lambertian shading with the
// view's sun, cast shadows, the materials' textures and their seasonal change, transient cars, the
// construction site, blur and noise. Deterministic and independent of the thread count.
RenderedView RenderView(const Scene& scene, const PushbroomCamera& camera, const EnuToGridMap& map, int width,
                        int height, const ViewConditions& conditions, const RenderOptions& options);

// Ray casting against the scene surface (the bilinear DSM), with a grid of block maxima to skip
// empty space.
class SceneRayCaster {
 public:
  SceneRayCaster(const Scene& scene, const EnuToGridMap& map);
  // The first point where origin + s * direction (ENU, s > 0) meets the surface, as (E, N, h).
  // Returns false when the ray leaves the grid first. The hit's height is within tolerance_m of the
  // surface under it.
  bool Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, Eigen::Vector3d* hit,
            double tolerance_m = 1e-7) const;
  // Whether the surface blocks the straight line from (column, row, h) towards `towards` (grid
  // frame: metres east, north and up per unit), e.g. the sun.
  bool Occluded(double column, double row, double h, const Eigen::Vector3d& towards) const;

 private:
  // How far (in cells) a point at height h can move horizontally without meeting the surface
  // (0 when it may meet it within one block), from the block maxima.
  // `level` gets the block maximum that allows it. Two cells short of a block: the bilinear surface
  // at a point reads the cells around it.
  double FreeReach(double column, double row, double h, double* level) const {
    for (const Level& l : levels_) {
      const double m = l.At(column, row);
      if (h > m) {
        *level = m;
        return l.block - 2;
      }
    }
    return 0;
  }
  const Scene* scene_;
  const EnuToGridMap* map_;
  double origin_h_;  // ellipsoidal height of the ENU origin: ENU up = h - origin_h_ (+ curvature)
  // Three levels of blocks (64, 16 and 4 cells); per block the maximum over it and its 8 neighbours, so
  // that a point above it is clear of the surface within one block in every direction.
  struct Level {
    int block = 8, blocks_x = 0, blocks_y = 0;
    std::vector<float> max;
    float At(double column, double row) const {
      int bx = static_cast<int>(column + 0.5) / block, by = static_cast<int>(row + 0.5) / block;
      bx = bx < 0 ? 0 : (bx >= blocks_x ? blocks_x - 1 : bx);
      by = by < 0 ? 0 : (by >= blocks_y ? blocks_y - 1 : by);
      return max[static_cast<std::size_t>(by) * blocks_x + bx];
    }
  };
  static constexpr int kLevels = 3;
  Level levels_[kLevels];
};

}  // namespace satstereo
