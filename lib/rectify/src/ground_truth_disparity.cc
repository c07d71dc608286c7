#include "satstereo/rectify/ground_truth_disparity.h"

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <limits>

#include "satstereo/core/error.h"
#include "satstereo/core/loop_failure.h"
#include "satstereo/geo/crs.h"
#include "satstereo/geo/geoid.h"
#include "satstereo/io/raster_dataset.h"

namespace satstereo {

GroundTruthDisparity DisparityFromDsm(const Rectification& rect, const RpcModel& left, const RpcModel& right,
                                      const DsmSurface& dsm, double step_m) {
  if (!(step_m > 0)) throw Error(ErrorCategory::kInvalidInput, "ground-truth disparity: the step must be > 0");
  GroundTruthDisparity out;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.disparity = Image<float>(rect.width, rect.height, nan);
  out.vertical = Image<float>(rect.width, rect.height, nan);
  const double top = dsm.max_h() + 1.0, bottom = dsm.min_h() - 1.0, middle = 0.5 * (top + bottom);
  LoopFailure failure;  // Localize and Project throw on points they cannot map
#pragma omp parallel for schedule(dynamic, 4)
  for (int v = 0; v < rect.height; ++v)
    failure.Run([&] {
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
    });
  failure.Rethrow();
  return out;
}

}  // namespace satstereo
