#include "satstereo/mvs/label_consistency.h"

#include <algorithm>
#include <cmath>

#include "satstereo/core/check.h"
#include "satstereo/core/error.h"
#include "satstereo/geo/projected_crs.h"
#include "satstereo/mvs/label_set.h"

namespace satstereo {

bool LabelConsistencyOptions::Check(std::string* why) const { return CheckFieldRanges(*this, why); }

LabelConsistencyOptions LabelConsistencyOptions::Buildings() {
  LabelConsistencyOptions o;
  o.labels = {6};
  return o;
}

LabelConsistencySummary FilterByLabelConsistency(const std::vector<LabelledView>& views,
                                                 const LabelConsistencyOptions& options, PointCloud* cloud) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "label consistency: " + why);
  for (const LabelledView& v : views) {
    if (v.rpc == nullptr) throw Error(ErrorCategory::kInvalidInput, "label consistency: a view without an RPC");
  }
  LabelConsistencySummary summary;
  if (options.labels.empty() || views.empty()) return summary;
  const LabelSet checked_labels(options.labels);

  const PointCloud& c = *cloud;
  std::vector<std::uint8_t> keep(c.size(), 1);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::uint8_t label = c.label[i];
    if (!checked_labels.Contains(label)) continue;
    double lon = 0, lat = 0;
    c.crs.Inverse({c.easting_m[i], c.northing_m[i]}, &lon, &lat);
    int seen = 0, agree = 0;
    for (const LabelledView& v : views) {
      const ImagePoint p = v.rpc->Project(lon, lat, c.height_m[i]);
      // Seen when its pixel is in the window (RPC00B: integers are pixel centres)...
      const double px = std::round(p.col) - v.x0, py = std::round(p.row) - v.y0;
      if (!(px >= 0 && py >= 0 && px < v.labels.width && py < v.labels.height)) continue;  // NaN too
      ++seen;
      // ... and agreeing when one of the four pixels whose centres surround it has its label: a label
      // edge is only known to the pixel.
      const int x = static_cast<int>(std::floor(p.col)) - v.x0, y = static_cast<int>(std::floor(p.row)) - v.y0;
      bool found = false;
      for (int yy = std::max(y, 0); yy <= std::min(y + 1, v.labels.height - 1) && !found; ++yy) {
        for (int xx = std::max(x, 0); xx <= std::min(x + 1, v.labels.width - 1) && !found; ++xx) {
          found = v.labels(xx, yy) == label;
        }
      }
      agree += found;
    }
    if (seen < options.min_views) continue;
    ++summary.checked;
    if (agree < options.min_agreement * seen) {
      keep[i] = 0;
      ++summary.dropped;
    }
  }
  if (summary.dropped > 0) cloud->KeepIf(keep);
  return summary;
}

}  // namespace satstereo
