#include "satstereo/io/dsm_surface.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>

#include "satstereo/core/error.h"
#include "satstereo/geo/crs.h"
#include "satstereo/io/raster_dataset.h"

namespace satstereo {

struct DsmSurface::Impl {
  std::uint64_t id = 0;  // tells the per-thread PROJ transforms of different DSMs apart
  Image<float> heights;
  std::array<double, 6> geo{};
  std::string crs;
  bool geographic = false;
};

DsmSurface::DsmSurface(const std::string& path) : impl_(std::make_unique<Impl>()) {
  static std::atomic<std::uint64_t> next_id{1};
  impl_->id = next_id++;
  const RasterDataset raster(path);
  if (!raster.geotransform()) throw Error(ErrorCategory::kInvalidInput, path + ": a DSM needs a geotransform");
  impl_->geo = *raster.geotransform();
  impl_->crs = raster.crs_wkt();
  if (impl_->crs.empty()) throw Error(ErrorCategory::kInvalidInput, path + ": a DSM needs a CRS");
  impl_->heights = raster.ReadAs<float>(1, PixelWindow{0, 0, raster.width(), raster.height()});
  const std::optional<double> nodata = raster.nodata();
  min_h_ = std::numeric_limits<float>::max();
  max_h_ = std::numeric_limits<float>::lowest();
  for (int y = 0; y < impl_->heights.height(); ++y) {
    for (int x = 0; x < impl_->heights.width(); ++x) {
      float& h = impl_->heights(x, y);
      if (nodata && h == *nodata) h = std::numeric_limits<float>::quiet_NaN();
      if (std::isfinite(h)) {
        min_h_ = std::min(min_h_, h);
        max_h_ = std::max(max_h_, h);
      }
    }
  }
  if (!(min_h_ <= max_h_)) throw Error(ErrorCategory::kInvalidInput, path + ": the DSM has no valid height");
}

DsmSurface::~DsmSurface() = default;

void DsmSurface::ToDsmCrs(double lon_deg, double lat_deg, double* x, double* y) const {
  // One PROJ transform per thread and DSM.
  thread_local std::uint64_t owner = 0;
  thread_local std::unique_ptr<CrsTransform> to_dsm;
  if (owner != impl_->id) {
    to_dsm = std::make_unique<CrsTransform>("EPSG:4326", impl_->crs);
    owner = impl_->id;
  }
  double z = 0;
  *x = lon_deg;
  *y = lat_deg;
  to_dsm->Forward(x, y, &z);
}

double DsmSurface::HeightAtCrs(double x, double y) const {
  const auto& g = impl_->geo;
  // Inverse of the (north-up or rotated) geotransform, cell centres at integers.
  const double det = g[1] * g[5] - g[2] * g[4];
  const double dx = x - g[0], dy = y - g[3];
  const double c = (g[5] * dx - g[2] * dy) / det - 0.5, r = (-g[4] * dx + g[1] * dy) / det - 0.5;
  const Image<float>& h = impl_->heights;
  if (!(c >= 0 && r >= 0 && c <= h.width() - 1 && r <= h.height() - 1)) return std::numeric_limits<double>::quiet_NaN();
  const int i = std::min(static_cast<int>(c), h.width() - 2), j = std::min(static_cast<int>(r), h.height() - 2);
  const double fx = c - i, fy = r - j;
  const double top = h(i, j) + fx * (h(i + 1, j) - h(i, j));
  const double bottom = h(i, j + 1) + fx * (h(i + 1, j + 1) - h(i, j + 1));
  return top + fy * (bottom - top);
}

double DsmSurface::HeightAt(double lon_deg, double lat_deg) const {
  double x = 0, y = 0;
  ToDsmCrs(lon_deg, lat_deg, &x, &y);
  return HeightAtCrs(x, y);
}

}  // namespace satstereo
