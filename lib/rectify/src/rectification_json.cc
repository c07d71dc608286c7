#include "satstereo/rectify/rectification_json.h"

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

Rectification RectificationFromJson(const nlohmann::json& j, const std::string& source) {
  try {
    Rectification r;
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) {
        r.left_map(row, col) = j.at("left_map").at(row).at(col).get<double>();
        r.right_map(row, col) = j.at("right_map").at(row).at(col).get<double>();
      }
    }
    r.min_disparity = j.at("disparity_range").at(0).get<int>();
    r.max_disparity = j.at("disparity_range").at(1).get<int>();
    r.residual_rms_px = j.at("residual_px").at("rms").get<double>();
    r.residual_max_px = j.at("residual_px").at("max").get<double>();
    r.width = j.at("left_size").at(0).get<int>();
    r.height = j.at("left_size").at(1).get<int>();
    r.right_width = j.at("right_size").at(0).get<int>();
    r.right_height = j.at("right_size").at(1).get<int>();
    r.tile = {j.at("tile").at(0).get<int>(), j.at("tile").at(1).get<int>(), j.at("tile").at(2).get<int>(),
              j.at("tile").at(3).get<int>()};
    r.min_h_m = j.at("height_range").at(0).get<double>();
    r.max_h_m = j.at("height_range").at(1).get<double>();
    r.num_correspondences = j.value("virtual_correspondences", 0);
    r.tile_box_width = j.value("tile_box_width", r.width - (r.max_disparity - r.min_disparity));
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

Rectification ReadRectificationJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorCategory::kIo, path + ": cannot open");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCategory::kInvalidInput, path + ": not JSON: " + e.what());
  }
  return RectificationFromJson(j, path);
}

}  // namespace satstereo
