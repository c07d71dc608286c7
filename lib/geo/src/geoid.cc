#include "satstereo/geo/geoid.h"

#include <cmath>
#include <filesystem>

#include "proj_context.h"
#include "satstereo/core/error.h"

namespace satstereo {

struct GeoidGrid::Impl {
  internal::ProjContext context;
  std::unique_ptr<PJ, internal::PjDeleter> shift;
};

GeoidGrid::GeoidGrid(const std::string& grid_path) : path_(grid_path), impl_(std::make_unique<Impl>()) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(grid_path, ec)) {
    throw Error(ErrorCategory::kIo, grid_path + ": geoid grid file does not exist");
  }
  // vgridshift computes z_out = z_in + multiplier * N; with multiplier 1, z_in = 0 gives N itself.
  // The path is absolute so that PROJ does not search its own grid directories (or the network).
  const std::string absolute = std::filesystem::absolute(grid_path).string();
  const std::string definition =
      "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad "
      "+step +proj=vgridshift +multiplier=1 +grids=" +
      absolute;
  impl_->shift.reset(proj_create(impl_->context.get(), definition.c_str()));
  if (!impl_->shift) {
    throw Error(ErrorCategory::kIo,
                grid_path + ": PROJ cannot read it as a geoid grid (" + impl_->context.LastError() + ")");
  }
}

GeoidGrid::~GeoidGrid() = default;

double GeoidGrid::UndulationM(double lon_deg, double lat_deg) const {
  if (!std::isfinite(lon_deg) || !std::isfinite(lat_deg)) {
    throw Error(ErrorCategory::kInvalidInput, path_ + ": geoid undulation asked at a non-finite position");
  }
  PJ* shift = impl_->shift.get();
  proj_errno_reset(shift);
  const PJ_COORD out = proj_trans(shift, PJ_FWD, proj_coord(lon_deg, lat_deg, 0.0, HUGE_VAL));
  if (proj_errno(shift) == PROJ_ERR_INVALID_OP_FILE_NOT_FOUND_OR_INVALID) {
    // PROJ reads a grid's rows when first asked: a truncated or corrupt file fails here.
    throw Error(ErrorCategory::kIo, path_ + ": PROJ cannot read the geoid grid (truncated or corrupt?)");
  }
  if (proj_errno(shift) != 0 || !std::isfinite(out.xyz.z)) {
    throw Error(ErrorCategory::kNoOverlap, path_ + ": no geoid undulation at (lon " + std::to_string(lon_deg) +
                                               ", lat " + std::to_string(lat_deg) + ")");
  }
  return out.xyz.z;
}

}  // namespace satstereo
