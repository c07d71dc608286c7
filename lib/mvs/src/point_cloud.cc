#include "satstereo/mvs/point_cloud.h"

#include "satstereo/core/huge_pages.h"

#include <algorithm>
#include <cassert>

namespace satstereo {

void PointCloud::Reserve(std::size_t n) {
  easting_m.reserve(n);
  northing_m.reserve(n);
  height_m.reserve(n);
  label.reserve(n);
  intensity.reserve(n);
  confidence.reserve(n);
  residual_m.reserve(n);
  pair_id.reserve(n);
  change_only.reserve(n);
}

void PointCloud::Resize(std::size_t n) {
  ResizeOnHugePages(easting_m, n);
  ResizeOnHugePages(northing_m, n);
  ResizeOnHugePages(height_m, n);
  ResizeOnHugePages(label, n);
  ResizeOnHugePages(intensity, n);
  ResizeOnHugePages(confidence, n);
  ResizeOnHugePages(residual_m, n);
  ResizeOnHugePages(pair_id, n);
  ResizeOnHugePages(change_only, n);
}

void PointCloud::Set(std::size_t i, double easting, double northing, double height, std::uint8_t point_label,
                     float point_intensity, float point_confidence, float point_residual, std::uint16_t point_pair,
                     std::uint8_t point_change_only) {
  easting_m[i] = easting;
  northing_m[i] = northing;
  height_m[i] = height;
  label[i] = point_label;
  intensity[i] = point_intensity;
  confidence[i] = point_confidence;
  residual_m[i] = point_residual;
  pair_id[i] = point_pair;
  change_only[i] = point_change_only;
}

void PointCloud::Add(double easting, double northing, double height, std::uint8_t point_label, float point_intensity,
                     float point_confidence, float point_residual, std::uint16_t point_pair,
                     std::uint8_t point_change_only) {
  easting_m.push_back(easting);
  northing_m.push_back(northing);
  height_m.push_back(height);
  label.push_back(point_label);
  intensity.push_back(point_intensity);
  confidence.push_back(point_confidence);
  residual_m.push_back(point_residual);
  pair_id.push_back(point_pair);
  change_only.push_back(point_change_only);
}

void PointCloud::Append(const PointCloud& other) {
  assert(other.empty() || empty() || other.crs == crs);
  if (empty()) crs = other.crs;
  const auto append = [](auto& to, const auto& from) { to.insert(to.end(), from.begin(), from.end()); };
  append(easting_m, other.easting_m);
  append(northing_m, other.northing_m);
  append(height_m, other.height_m);
  append(label, other.label);
  append(intensity, other.intensity);
  append(confidence, other.confidence);
  append(residual_m, other.residual_m);
  append(pair_id, other.pair_id);
  append(change_only, other.change_only);
}

void PointCloud::KeepIf(const std::vector<std::uint8_t>& keep) {
  assert(keep.size() == size());
  const auto compact = [&](auto& values) {
    std::size_t out = 0;
    for (std::size_t i = 0; i < keep.size(); ++i) {
      if (keep[i]) values[out++] = values[i];
    }
    values.resize(out);
  };
  compact(easting_m);
  compact(northing_m);
  compact(height_m);
  compact(label);
  compact(intensity);
  compact(confidence);
  compact(residual_m);
  compact(pair_id);
  compact(change_only);
}

MapBounds BoundsOf(const PointCloud& cloud) {
  MapBounds b;
  if (cloud.empty()) return b;
  const auto [min_e, max_e] = std::minmax_element(cloud.easting_m.begin(), cloud.easting_m.end());
  const auto [min_n, max_n] = std::minmax_element(cloud.northing_m.begin(), cloud.northing_m.end());
  b.min_e = *min_e;
  b.max_e = *max_e;
  b.min_n = *min_n;
  b.max_n = *max_n;
  return b;
}

}  // namespace satstereo
