#include "satstereo/mvs/label_consistency.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "satstereo/core/check.h"
#include "satstereo/core/error.h"
#include "satstereo/geo/local_inverse_projection.h"
#include "satstereo/geo/projected_crs.h"
#include "satstereo/mvs/label_set.h"
#include "satstereo/rpc/rpc_kernels.h"

namespace satstereo {

namespace {
constexpr std::size_t kChunk = 256;
constexpr double kInverseBoundM = 1e-4;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}  // namespace

bool LabelConsistencyOptions::Check(std::string* why) const { return CheckFieldRanges(*this, why); }

LabelConsistencyOptions LabelConsistencyOptions::Buildings() {
  LabelConsistencyOptions o;
  o.labels = {6};
  return o;
}

LabelConsistencySummary FilterByLabelConsistency(const std::vector<LabelledView>& views,
                                                 const LabelConsistencyOptions& options, PointCloud* cloud,
                                                 std::vector<std::uint8_t>* kept,
                                                 const std::array<double, 2>* pair_days) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "label consistency: " + why);
  for (const LabelledView& v : views) {
    if (v.rpc == nullptr) throw Error(ErrorCategory::kInvalidInput, "label consistency: a view without an RPC");
  }
  LabelConsistencySummary summary;
  if (kept != nullptr) kept->assign(cloud->size(), 1);
  if (options.labels.empty() || views.empty()) return summary;
  const LabelSet checked_labels(options.labels);

  const PointCloud& c = *cloud;
  std::vector<std::uint8_t> keep(c.size(), 1);
  std::vector<std::size_t> checked;  // the points with a checked label
  MapBounds box{kInfinity, kInfinity, -kInfinity, -kInfinity};
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!checked_labels.Contains(c.label[i])) continue;
    checked.push_back(i);
    box = {std::min(box.min_e, c.easting_m[i]), std::min(box.min_n, c.northing_m[i]),
           std::max(box.max_e, c.easting_m[i]), std::max(box.max_n, c.northing_m[i])};
  }
  if (checked.empty()) return summary;
  // The points' longitudes and latitudes from cubics over their box when those are within
  // kInverseBoundM of the CRS's inverse (a job's box: micrometres), else from the inverse itself.
  std::optional<LocalInverseProjection> fit;
  if (std::isfinite(box.min_e) && std::isfinite(box.max_e) && std::isfinite(box.min_n) && std::isfinite(box.max_n)) {
    fit.emplace(c.crs, box);
    if (!(fit->max_error_m() < kInverseBoundM)) fit.reset();
  }
  // A chunk of points at a time: their ground coordinates, then each view's projection of them (the
  // RPC's SIMD kernel), then each point's vote.
  std::array<double, kChunk> lon, lat, h, col, row;
  std::array<int, kChunk> seen, agree;
  // With pair_days: the first and last days of the views that agree and of those that disagree.
  std::array<double, kChunk> agree_first, agree_last, disagree_first, disagree_last;
  bool dated = pair_days != nullptr && std::isfinite((*pair_days)[0]) && std::isfinite((*pair_days)[1]);
  for (const LabelledView& v : views) dated = dated && std::isfinite(v.day);
  for (std::size_t begin = 0; begin < checked.size(); begin += kChunk) {
    const std::size_t n = std::min(kChunk, checked.size() - begin);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = checked[begin + k];
      const MapPoint m{c.easting_m[i], c.northing_m[i]};
      if (fit) {
        fit->Inverse(m, &lon[k], &lat[k]);
      } else {
        c.crs.Inverse(m, &lon[k], &lat[k]);
      }
      h[k] = c.height_m[i];
      seen[k] = agree[k] = 0;
      if (dated) {
        agree_first[k] = std::min((*pair_days)[0], (*pair_days)[1]);
        agree_last[k] = std::max((*pair_days)[0], (*pair_days)[1]);
        disagree_first[k] = kInfinity;
        disagree_last[k] = -kInfinity;
      }
    }
    for (const LabelledView& v : views) {
      rpc_kernels::Project(*v.rpc, lon.data(), lat.data(), h.data(), col.data(), row.data(), n);
      for (std::size_t k = 0; k < n; ++k) {
        const std::uint8_t label = c.label[checked[begin + k]];
        // Seen when its pixel is in the window (RPC00B: integers are pixel centres)...
        const double px = std::round(col[k]) - v.x0, py = std::round(row[k]) - v.y0;
        if (!(px >= 0 && py >= 0 && px < v.labels.width && py < v.labels.height)) continue;  // NaN too
        ++seen[k];
        // ... and agreeing when one of the four pixels whose centres surround it has its label: a
        // label edge is only known to the pixel.
        const int x = static_cast<int>(std::floor(col[k])) - v.x0, y = static_cast<int>(std::floor(row[k])) - v.y0;
        bool found = false;
        for (int yy = std::max(y, 0); yy <= std::min(y + 1, v.labels.height - 1) && !found; ++yy) {
          for (int xx = std::max(x, 0); xx <= std::min(x + 1, v.labels.width - 1) && !found; ++xx) {
            found = v.labels(xx, yy) == label;
          }
        }
        agree[k] += found;
        if (dated) {
          double& first = found ? agree_first[k] : disagree_first[k];
          double& last = found ? agree_last[k] : disagree_last[k];
          first = std::min(first, v.day);
          last = std::max(last, v.day);
        }
      }
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (seen[k] < options.min_views) continue;
      ++summary.checked;
      if (agree[k] < options.min_agreement * seen[k]) {
        // Its own two views agree besides the `agree` others.
        const bool changed = dated && seen[k] - agree[k] >= 2 &&
                             (disagree_last[k] < agree_first[k] || disagree_first[k] > agree_last[k]);
        if (changed) {
          ++summary.kept_for_change;
          cloud->change_only[checked[begin + k]] = 1;
          continue;
        }
        keep[checked[begin + k]] = 0;
        ++summary.dropped;
      }
    }
  }
  if (summary.dropped > 0) cloud->KeepIf(keep);
  if (kept != nullptr) *kept = std::move(keep);
  return summary;
}

}  // namespace satstereo
