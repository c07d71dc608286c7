#include "satstereo/rectify/ground_truth_disparity.h"

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <limits>

#include "satstereo/core/error.h"
#include "satstereo/geo/crs.h"
#include "satstereo/geo/geoid.h"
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

DemHeightRange HeightRangeFromDem(const RpcModel& left, const TileWindow& tile, const DsmSurface& dem,
                                  const GeoidGrid* geoid, double margin_m) {
  if (!(margin_m >= 0)) throw Error(ErrorCategory::kInvalidInput, "DEM height range: the margin must be >= 0");
  DemHeightRange range;
  range.min_h_m = std::numeric_limits<double>::max();
  range.max_h_m = std::numeric_limits<double>::lowest();
  constexpr int kGrid = 16;
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const double x = tile.x + (tile.width - 1) * i / (kGrid - 1.0);
      const double y = tile.y + (tile.height - 1) * j / (kGrid - 1.0);
      double h = left.height_off, lon = 0, lat = 0;
      bool on_dem = false;
      for (int k = 0; k < 8; ++k) {
        left.Localize(x, y, h, &lon, &lat);
        double ground = dem.HeightAt(lon, lat);
        if (!std::isfinite(ground)) break;
        if (geoid != nullptr) ground = geoid->GeoidToEllipsoidalHeight(lon, lat, ground);
        on_dem = true;
        const bool converged = std::abs(ground - h) < 0.5;
        h = ground;
        if (converged) break;
      }
      if (!on_dem) continue;
      range.min_h_m = std::min(range.min_h_m, h);
      range.max_h_m = std::max(range.max_h_m, h);
      ++range.samples;
    }
  }
  if (range.samples == 0) throw Error(ErrorCategory::kNoOverlap, "DEM height range: the tile is not on the DEM");
  range.min_h_m -= margin_m;
  range.max_h_m += margin_m;
  return range;
}

GroundTruthDisparity DisparityFromDsm(const Rectification& rect, const RpcModel& left, const RpcModel& right,
                                      const DsmSurface& dsm, double step_m) {
  if (!(step_m > 0)) throw Error(ErrorCategory::kInvalidInput, "ground-truth disparity: the step must be > 0");
  GroundTruthDisparity out;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.disparity = Image<float>(rect.width, rect.height, nan);
  out.vertical = Image<float>(rect.width, rect.height, nan);
  const double top = dsm.max_h() + 1.0, bottom = dsm.min_h() - 1.0, middle = 0.5 * (top + bottom);
#pragma omp parallel for schedule(dynamic, 4)
  for (int v = 0; v < rect.height; ++v) {
    for (int u = 0; u < rect.width; ++u) {
      const Eigen::Vector2d p = rect.RectifiedToLeft(u, v);
      // The line of sight in the DSM's CRS, exact at the top, the middle and the bottom of the range
      // and quadratic in h between them (its curvature over a DSM's height range is far below a
      // millimetre; the final point is localized exactly).
      Eigen::Vector2d at[3];
      const double levels[3] = {top, middle, bottom};
      for (int k = 0; k < 3; ++k) {
        double lon = 0, lat = 0;
        left.Localize(p.x(), p.y(), levels[k], &lon, &lat);
        dsm.ToDsmCrs(lon, lat, &at[k].x(), &at[k].y());
      }
      const double span = top - middle;
      auto ray = [&](double h) {
        const double t = (h - middle) / span;  // 1 at the top, -1 at the bottom
        return at[1] + 0.5 * t * (at[0] - at[2]) + 0.5 * t * t * (at[0] + at[2] - 2.0 * at[1]);
      };
      // g(h) = DSM under the ray at height h, minus h: negative above the surface.
      auto g = [&](double h) {
        const Eigen::Vector2d xy = ray(h);
        return dsm.HeightAtCrs(xy.x(), xy.y()) - h;
      };
      double h_above = top;
      double g_above = g(top);
      bool found = false;
      for (double h = top - step_m; h >= bottom; h -= step_m) {
        const double value = g(h);
        if (std::isfinite(value) && value >= 0) {
          if (!(g_above < 0)) break;    // starts under the surface or at the DSM's edge: no answer
          double lo = h, hi = h_above;  // g(lo) >= 0 > g(hi)
          for (int k = 0; k < 40 && hi - lo > 1e-6; ++k) {
            const double mid = 0.5 * (lo + hi);
            (g(mid) >= 0 ? lo : hi) = mid;
          }
          h_above = lo;
          found = true;
          break;
        }
        h_above = h;
        g_above = value;
      }
      if (!found) continue;
      double lon = 0, lat = 0;
      left.Localize(p.x(), p.y(), h_above, &lon, &lat);
      const ImagePoint q = right.Project(lon, lat, h_above);
      const Eigen::Vector2d r = rect.RightToRectified(q.col, q.row);
      out.disparity(u, v) = static_cast<float>(u - r.x());
      out.vertical(u, v) = static_cast<float>(r.y() - v);
    }
  }
  return out;
}

}  // namespace satstereo
