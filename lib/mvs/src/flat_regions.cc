#include "satstereo/mvs/flat_regions.h"

#include <cmath>

#include "satstereo/core/check.h"
#include "satstereo/core/error.h"
#include "satstereo/core/order_statistics.h"
#include "satstereo/mvs/label_set.h"

namespace satstereo {

bool FlatRegionOptions::Check(std::string* why) const {
  if (min_cells < 1) return CheckFailed(why, "min_cells must be >= 1");
  for (const std::uint8_t l : labels) {
    if (l == kNoLabel) return CheckFailed(why, "labels must not hold 0 (the empty cells' label)");
  }
  return true;
}

FlatRegionSummary FlattenRegions(const FlatRegionOptions& options, FusedRasters* rasters) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "flat regions: " + why);
  FlatRegionSummary summary;
  if (options.labels.empty()) return summary;
  const LabelSet listed(options.labels);
  FusedRasters& r = *rasters;
  const int width = r.labels.width(), height = r.labels.height();
  // Flood fill, row major: each region is found at its first cell.
  std::vector<std::uint8_t> visited(static_cast<std::size_t>(width) * height, 0);
  std::vector<std::size_t> stack, region;
  std::vector<float> heights;
  for (int y0 = 0; y0 < height; ++y0) {
    for (int x0 = 0; x0 < width; ++x0) {
      const std::size_t k0 = static_cast<std::size_t>(y0) * width + x0;
      if (visited[k0] || !listed.Contains(r.labels(x0, y0))) continue;
      const std::uint8_t label = r.labels(x0, y0);
      region.clear();
      stack.assign(1, k0);
      visited[k0] = 1;
      while (!stack.empty()) {
        const std::size_t k = stack.back();
        stack.pop_back();
        region.push_back(k);
        const int x = static_cast<int>(k % width), y = static_cast<int>(k / width);
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= width || yy >= height) continue;
            const std::size_t kk = static_cast<std::size_t>(yy) * width + xx;
            if (visited[kk] || r.labels(xx, yy) != label) continue;
            visited[kk] = 1;
            stack.push_back(kk);
          }
        }
      }
      if (static_cast<int>(region.size()) < options.min_cells) continue;
      heights.clear();
      for (const std::size_t k : region) {
        const float h = r.dsm(static_cast<int>(k % width), static_cast<int>(k / width));
        if (std::isfinite(h)) heights.push_back(h);
      }
      if (heights.empty()) continue;
      const auto level = static_cast<float>(MedianInPlace(&heights));
      for (const std::size_t k : region) {
        float& h = r.dsm(static_cast<int>(k % width), static_cast<int>(k / width));
        if (std::isfinite(h)) h = level;
      }
      ++summary.regions;
      summary.cells += static_cast<std::int64_t>(region.size());
      summary.heights.push_back(level);
    }
  }
  return summary;
}

}  // namespace satstereo
