#include "ground_windows.h"

#include <algorithm>
#include <vector>

namespace satstereo::internal {

PixelWindow WindowOf(const RpcModel& rpc, int width, int height, const std::array<double, 4>& box,
                     const ProjectedCrs& crs, double min_h, double max_h, int min_size_px) {
  std::vector<GeodeticPoint> points;
  for (int i = 0; i <= 2; ++i) {
    for (int j = 0; j <= 2; ++j) {
      double lon = 0, lat = 0;
      crs.Inverse({box[0] + (box[2] - box[0]) * i / 2.0, box[1] + (box[3] - box[1]) * j / 2.0}, &lon, &lat);
      points.push_back({lon, lat, min_h});
      points.push_back({lon, lat, max_h});
    }
  }
  return WindowOfGroundPoints(rpc, width, height, points, min_size_px);
}

PixelWindow Widened(const PixelWindow& w, int margin_px, int width, int height) {
  const int x0 = std::max(0, w.x - margin_px), y0 = std::max(0, w.y - margin_px);
  return PixelWindow{x0, y0, std::min(width, w.x + w.width + margin_px) - x0,
                     std::min(height, w.y + w.height + margin_px) - y0};
}

}  // namespace satstereo::internal
