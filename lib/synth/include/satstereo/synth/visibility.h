#pragma once

#include <cstdint>

#include "satstereo/core/image.h"
#include "satstereo/synth/ground_map.h"
#include "satstereo/synth/pushbroom_camera.h"
#include "satstereo/synth/scene.h"

namespace satstereo {

// Which cells of the scene's grid a view sees: 1 where the surface point at the cell's centre
// projects into the width x height image and the line from it to the satellite (along the viewing
// ray of the pixel it projects to) clears the surface, the same bilinear surface the renderer's rays
// hit; 0 elsewhere (occluded, outside the image). Deterministic, independent of the thread count.
Image<std::uint8_t> VisibleCells(const Scene& scene, const PushbroomCamera& camera, const EnuToGridMap& map, int width,
                                 int height);

}  // namespace satstereo
