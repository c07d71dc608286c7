#pragma once

// Registration of one DSM to another on the same grid: a horizontal shift searched over
// +-max_shift_m at the grid's resolution (the integer shift with the least mean |dz - median dz|, then
// a quadratic refinement of the best cell), then the vertical offset as the median height
// difference. Fusion's co-registration moves each pair's points by it; eval registers a DSM to its
// ground truth with it before scoring, as the IARPA MVS3DM / DFC2019 protocols do.

#include <array>

#include "satstereo/core/image.h"
#include "satstereo/core/schema.h"

namespace satstereo {

struct DsmRegistration {
  bool applied = false;
  double dx_px = 0, dy_px = 0;  // the DSM moved by (+dx, +dy) cells (east, south) matches the truth
  double dx_m = 0, dy_m = 0;    // the same on the ground (east, north positive)
  double dz_m = 0;              // the DSM's heights minus this match the truth
  double score_m = 0;           // mean |dz - median dz| at the shift found

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"applied", "", 0, 0, "false: no shift was searched or none was found"}, o.applied);
    visit(Field{"dx_px", "px", 0, 0, "the DSM moved by +dx cells (east) matches the truth"}, o.dx_px);
    visit(Field{"dy_px", "px", 0, 0, "the DSM moved by +dy cells (south) matches the truth"}, o.dy_px);
    visit(Field{"dx_m", "m", 0, 0, "the same shift on the ground, east positive"}, o.dx_m);
    visit(Field{"dy_m", "m", 0, 0, "the same shift on the ground, north positive"}, o.dy_m);
    visit(Field{"dz_m", "m", 0, 0, "the DSM's heights minus this match the truth"}, o.dz_m);
    visit(Field{"score_m", "m", 0, 0, "mean |dz - median dz| at the shift found"}, o.score_m);
  }
};

// Finds the registration of `dsm` to `truth` (the same grid). `cell_m` is the grid's cell size on
// the ground (x, y), to express the shifts and the search radius in metres.
DsmRegistration RegisterDsm(ImageView<const float> dsm, ImageView<const float> truth, std::array<double, 2> cell_m,
                            double max_shift_m);

// `dsm` moved by (dx, dy) cells (bilinear), minus dz.
Image<float> ApplyRegistration(ImageView<const float> dsm, const DsmRegistration& registration);

}  // namespace satstereo
