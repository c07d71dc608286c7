#pragma once

// The 3-D points of one pair (or one tile of one pair) in a projected CRS, structure of arrays: what
// triangulation produces, fusion bins and the PLY writer streams.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "satstereo/geo/projected_crs.h"

namespace satstereo {

// Label of a point whose pair had no label image.
inline constexpr std::uint8_t kNoLabel = 0;

struct PointCloud {
  ProjectedCrs crs;
  std::vector<double> easting_m, northing_m, height_m;  // in crs, and the WGS 84 ellipsoidal height
  std::vector<std::uint8_t> label;                      // US3D / LAS code, kNoLabel when none
  std::vector<float> intensity;                         // the left image's value at the pixel
  std::vector<float> confidence;                        // the matcher's, in [0, 1] (1 when none)
  std::vector<float> residual_m;                        // distance between the two rays
  std::vector<std::uint16_t> pair_id;
  // 1 for a point the label check kept only because the scene changed between the dates
  // (FilterByLabelConsistency's pair_days): fusion uses it only in a cell it finds changed.
  std::vector<std::uint8_t> change_only;

  std::size_t size() const { return height_m.size(); }
  bool empty() const { return height_m.empty(); }
  void Reserve(std::size_t n);
  // n points (new ones zero), and point i set in place: for writers that know where each point goes.
  void Resize(std::size_t n);
  void Set(std::size_t i, double easting, double northing, double height, std::uint8_t point_label,
           float point_intensity, float point_confidence, float point_residual, std::uint16_t point_pair,
           std::uint8_t point_change_only = 0);
  void Add(double easting, double northing, double height, std::uint8_t point_label, float point_intensity,
           float point_confidence, float point_residual, std::uint16_t point_pair, std::uint8_t point_change_only = 0);
  // Appends all of another cloud of the same CRS.
  void Append(const PointCloud& other);
  // Keeps the points i with keep[i] != 0, in their order; keep has size() entries.
  void KeepIf(const std::vector<std::uint8_t>& keep);
};

// The horizontal bounding box of a cloud (empty clouds give min > max).
MapBounds BoundsOf(const PointCloud& cloud);

}  // namespace satstereo
