#include "satstereo/rectify/rectification_json.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>

#include "satstereo/core/error.h"
#include "satstereo/io/json_file.h"

namespace satstereo {

namespace {
nlohmann::json Rows(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}
}  // namespace

nlohmann::json RectificationToJson(const Rectification& rect) {
  return {{"left_map", Rows(rect.left_map)},
          {"right_map", Rows(rect.right_map)},
          {"disparity_range", {rect.min_disparity, rect.max_disparity}},
          {"residual_px", {{"rms", rect.residual_rms_px}, {"max", rect.residual_max_px}}},
          {"pixel_convention", "RPC00B: the centre of the first pixel is (0, 0), full images and crops alike"},
          {"disparity_convention", "x_right = x_left - d in the rectified crops"},
          {"left_size", {rect.width, rect.height}},
          {"right_size", {rect.right_width, rect.right_height}},
          {"tile", {rect.tile.x, rect.tile.y, rect.tile.width, rect.tile.height}},
          {"tile_box_width", rect.tile_box_width},
          {"height_range", {rect.min_h_m, rect.max_h_m}},
          {"virtual_correspondences", rect.num_correspondences}};
}

namespace {

// An integer of the file, refused unless it is a JSON integer within [lo, hi] (a float or a huge
// value would wrap or be undefined when converted).
int IntIn(const nlohmann::json& v, int lo, int hi, const std::string& what, const std::string& source) {
  if (!v.is_number_integer() || v.get<std::int64_t>() < lo || v.get<std::int64_t>() > hi) {
    throw Error(ErrorCategory::kInvalidInput, source + ": " + what + " must be an integer in [" + std::to_string(lo) +
                                                  ", " + std::to_string(hi) + "], got " + v.dump());
  }
  return static_cast<int>(v.get<std::int64_t>());
}

double Finite(const nlohmann::json& v, const std::string& what, const std::string& source) {
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw Error(ErrorCategory::kInvalidInput, source + ": " + what + " is not finite");
  return x;
}

// Affine and invertible: the resampling and the triangulation invert both maps.
void CheckMap(const Eigen::Matrix3d& m, const std::string& what, const std::string& source) {
  if (m(2, 0) != 0 || m(2, 1) != 0 || m(2, 2) != 1 || !(std::abs(m.topLeftCorner<2, 2>().determinant()) > 1e-12)) {
    throw Error(ErrorCategory::kInvalidInput, source + ": " + what + " is not an invertible affine map");
  }
}

}  // namespace

Rectification RectificationFromJson(const nlohmann::json& j, const std::string& source) {
  constexpr int kMaxSize = 1 << 20, kMaxDisparity = 1 << 20;
  try {
    Rectification r;
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) {
        r.left_map(row, col) = Finite(j.at("left_map").at(row).at(col), "left_map", source);
        r.right_map(row, col) = Finite(j.at("right_map").at(row).at(col), "right_map", source);
      }
    }
    CheckMap(r.left_map, "left_map", source);
    CheckMap(r.right_map, "right_map", source);
    r.min_disparity = IntIn(j.at("disparity_range").at(0), -kMaxDisparity, kMaxDisparity, "disparity_range", source);
    r.max_disparity = IntIn(j.at("disparity_range").at(1), r.min_disparity, kMaxDisparity, "disparity_range", source);
    r.residual_rms_px = Finite(j.at("residual_px").at("rms"), "residual_px", source);
    r.residual_max_px = Finite(j.at("residual_px").at("max"), "residual_px", source);
    r.width = IntIn(j.at("left_size").at(0), 1, kMaxSize, "left_size", source);
    r.height = IntIn(j.at("left_size").at(1), 1, kMaxSize, "left_size", source);
    r.right_width = IntIn(j.at("right_size").at(0), 1, kMaxSize, "right_size", source);
    r.right_height = IntIn(j.at("right_size").at(1), 1, kMaxSize, "right_size", source);
    r.tile = {
        IntIn(j.at("tile").at(0), 0, kMaxSize, "tile", source), IntIn(j.at("tile").at(1), 0, kMaxSize, "tile", source),
        IntIn(j.at("tile").at(2), 0, kMaxSize, "tile", source), IntIn(j.at("tile").at(3), 0, kMaxSize, "tile", source)};
    r.min_h_m = Finite(j.at("height_range").at(0), "height_range", source);
    r.max_h_m = Finite(j.at("height_range").at(1), "height_range", source);
    if (!(r.min_h_m <= r.max_h_m)) throw Error(ErrorCategory::kInvalidInput, source + ": height_range is inverted");
    r.num_correspondences = j.contains("virtual_correspondences")
                                ? IntIn(j.at("virtual_correspondences"), 0, kMaxSize, "virtual_correspondences", source)
                                : 0;
    const std::int64_t box = std::int64_t{r.width} - (std::int64_t{r.max_disparity} - r.min_disparity);
    // Absent or 0 (unknown): the crop without the range's width.
    r.tile_box_width =
        j.contains("tile_box_width") ? IntIn(j.at("tile_box_width"), 0, r.width, "tile_box_width", source) : 0;
    if (r.tile_box_width == 0) r.tile_box_width = static_cast<int>(std::max<std::int64_t>(box, 1));
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCategory::kInvalidInput, source + ": not a rectification: " + e.what());
  }
}

void WriteRectificationJson(const std::string& path, const Rectification& rect, const nlohmann::json& extra) {
  nlohmann::json j = RectificationToJson(rect);
  if (extra.is_object()) {
    for (const auto& [key, value] : extra.items()) j[key] = value;
  }
  WriteJsonFile(path, j);
}

Rectification ReadRectificationJson(const std::string& path) { return RectificationFromJson(ReadJsonFile(path), path); }

}  // namespace satstereo
