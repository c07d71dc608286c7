#pragma once

#include <cstdint>

#include "satstereo/core/image.h"
#include "satstereo/synth/ground_map.h"
#include "satstereo/synth/pushbroom_camera.h"
#include "satstereo/synth/scene.h"
#include "satstereo/synth/solar_position.h"

namespace satstereo {

// Which cells of the scene's grid a view sees: 1 where the surface point at the cell's centre
// projects into the width x height image and the line from it to the satellite (along the viewing
// ray of the pixel it projects to) clears the surface, the same bilinear surface the renderer's rays
// hit; 0 elsewhere (occluded, outside the image). Deterministic, independent of the thread count.
Image<std::uint8_t> VisibleCells(const Scene& scene, const PushbroomCamera& camera, const EnuToGridMap& map, int width,
                                 int height);

// The direction towards the sun in the grid frame (metres east, north and up per unit), as the
// renderer shades with it.
Eigen::Vector3d SunDirectionOnGrid(const EnuToGridMap& map, const SunAngles& sun);

// Which cells of the scene's grid the sun reaches: 1 where the line from 5 cm above the cell's
// centre towards the sun clears the surface, 0 in cast shadow. The renderer's shadow map, so the
// oracle's and the images' shadows are the same. Deterministic, independent of the thread count.
Image<std::uint8_t> SunlitCells(const Scene& scene, const EnuToGridMap& map, const SunAngles& sun);

}  // namespace satstereo
