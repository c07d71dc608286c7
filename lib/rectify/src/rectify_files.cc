#include "satstereo/rectify/rectify_files.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "satstereo/core/error.h"
#include "satstereo/core/outputs_and_inputs.h"
#include "satstereo/geo/geoid.h"
#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/image_metadata.h"
#include "satstereo/io/options_json.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rectify/ground_truth_disparity.h"
#include "satstereo/rectify/rectification_json.h"
#include "satstereo/rectify/rectify_tile.h"
#include "satstereo/rectify/resample.h"

namespace satstereo {

namespace {

// The left-image window of a lon/lat box at height h: the bounding box of its projected corners
// and edge midpoints, clipped to the image.
PixelWindow WindowOfAoi(const RpcModel& rpc, const LonLatBox& box, double h, int width, int height,
                        const std::string& image) {
  if (!(box.min_lon < box.max_lon && box.min_lat < box.max_lat)) {
    throw Error(ErrorCategory::kInvalidInput, "rectify: the AOI is empty or inverted");
  }
  std::vector<GeodeticPoint> points;
  for (double u : {0.0, 0.5, 1.0}) {
    for (double v : {0.0, 0.5, 1.0}) {
      points.push_back(
          {box.min_lon + u * (box.max_lon - box.min_lon), box.min_lat + v * (box.max_lat - box.min_lat), h});
    }
  }
  const PixelWindow window = WindowOfGroundPoints(rpc, width, height, points, 8);
  if (window.width == 0) throw Error(ErrorCategory::kNoOverlap, image + ": the AOI is not in the image");
  return window;
}

std::string DateOf(const std::string& path) {
  const ImageMetadata m = ReadImageMetadata(path);
  return m.acquisition_time ? m.acquisition_time->ToIso8601() : "";
}

}  // namespace

RectifyFilesResult RectifyFiles(const RectifyFilesRequest& q, const std::string& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  const RasterDataset left_image(q.left_image), right_image(q.right_image);
  const RpcModel left = ReadRpc(q.left_image, q.left_rpc), right = ReadRpc(q.right_image, q.right_rpc);
  double min_h = q.min_h, max_h = q.max_h;
  RectifyFilesResult result;
  result.height_range_source = "given";
  PixelWindow tile;
  if (q.window) {
    tile = *q.window;
    // Outside the image altogether: no overlap (exit 6), as dsm's roi_px; partly outside: a bad window.
    if (tile.width > 0 && tile.height > 0 &&
        (tile.x >= left_image.width() || tile.y >= left_image.height() || tile.x + tile.width <= 0 ||
         tile.y + tile.height <= 0)) {
      throw Error(ErrorCategory::kNoOverlap, q.left_image + ": the window lies outside the image (" +
                                                 std::to_string(left_image.width()) + " x " +
                                                 std::to_string(left_image.height()) + ")");
    }
    if (tile.x < 0 || tile.y < 0 || tile.x + tile.width > left_image.width() ||
        tile.y + tile.height > left_image.height()) {
      throw Error(ErrorCategory::kInvalidInput, q.left_image + ": the window is not inside the image (" +
                                                    std::to_string(left_image.width()) + " x " +
                                                    std::to_string(left_image.height()) + ")");
    }
  } else if (q.aoi) {
    // The AOI's window at the DEM's or the given heights' middle (the RPC's own without either).
    const double h = q.has_height_range ? 0.5 * (q.min_h + q.max_h) : left.height_off;
    tile = WindowOfAoi(left, *q.aoi, h, left_image.width(), left_image.height(), q.left_image);
  } else {
    throw Error(ErrorCategory::kInvalidInput, "rectify: give a window or an AOI");
  }
  TileRectifyRequest t;
  t.tile = tile;
  t.has_height_range = q.has_height_range;
  t.min_h = min_h;
  t.max_h = max_h;
  std::unique_ptr<DsmSurface> dem;
  std::unique_ptr<GeoidGrid> geoid;
  if (!q.has_height_range && !q.dem.empty()) {
    dem = std::make_unique<DsmSurface>(q.dem);
    if (!q.geoid.empty()) geoid = std::make_unique<GeoidGrid>(q.geoid);
    t.dem = dem.get();
    t.geoid = geoid.get();
    t.dem_name = q.dem;
    t.geoid_name = q.geoid;
  }
  t.dem_margin_m = q.dem_margin_m;
  t.options = q.options;
  t.correct_pointing = q.correct_pointing;
  t.sift = q.sift;
  std::unique_ptr<RasterDataset> labels;
  if (!q.left_labels.empty()) {
    labels = std::make_unique<RasterDataset>(q.left_labels);
    t.left_labels = labels.get();
  }
  {
    // Before the work: no output may replace an input (rectify A/left.tif A/right.tif --out A).
    const std::filesystem::path d(out_dir);
    std::vector<std::string> outputs;
    for (const char* name : {"left.tif", "right.tif", "left_mask.tif", "right_mask.tif", "left_labels.tif",
                             "gt_disparity.tif", "rectification.json"}) {
      outputs.push_back((d / name).string());
    }
    CheckOutputsSpareInputs(outputs, {q.left_image, q.right_image, q.left_rpc, q.right_rpc, q.dem, q.geoid,
                                      q.left_labels, q.ground_truth_dsm});
  }
  RectifiedTile crops = RectifyTile(left_image, right_image, left, right, t);
  result.rect = crops.rect;
  result.height_range_source = crops.height_range_source;
  result.pointing = crops.pointing;
  const Rectification& r = result.rect;
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw Error(ErrorCategory::kIo, out_dir + ": cannot create the output folder: " + ec.message());
  const std::filesystem::path dir(out_dir);
  GeoTiffOptions plain;
  plain.cloud_optimized = false;
  GeoTiffOptions pixels = plain;
  pixels.nodata = 0;
  GeoReference none;
  const Image<std::uint16_t>& l = crops.left;
  const Image<std::uint16_t>& rr = crops.right;
  const Image<std::uint8_t>& left_mask = crops.left_mask;
  const Image<std::uint8_t>& right_mask = crops.right_mask;
  WriteGeoTiff<std::uint16_t>((dir / "left.tif").string(), l.view(), none, pixels);
  WriteGeoTiff<std::uint16_t>((dir / "right.tif").string(), rr.view(), none, pixels);
  WriteGeoTiff<std::uint8_t>((dir / "left_mask.tif").string(), left_mask.view(), none, plain);
  WriteGeoTiff<std::uint8_t>((dir / "right_mask.tif").string(), right_mask.view(), none, plain);
  nlohmann::json files = {
      {"left", "left.tif"}, {"right", "right.tif"}, {"left_mask", "left_mask.tif"}, {"right_mask", "right_mask.tif"}};
  if (!q.left_labels.empty()) {
    WriteGeoTiff<std::uint8_t>((dir / "left_labels.tif").string(), crops.left_labels.view(), none, plain);
    files["left_labels"] = "left_labels.tif";
  }
  if (!q.ground_truth_dsm.empty()) {
    const DsmSurface dsm(q.ground_truth_dsm);
    const GroundTruthDisparity gt = DisparityFromDsm(r, left, right, dsm);
    GeoTiffOptions f32 = plain;
    f32.nodata = std::numeric_limits<double>::quiet_NaN();
    WriteGeoTiff<float>((dir / "gt_disparity.tif").string(), {gt.disparity.view(), gt.vertical.view()}, none, f32);
    files["gt_disparity"] = "gt_disparity.tif";
  }
  nlohmann::json extra = {{"left_image", q.left_image},
                          {"right_image", q.right_image},
                          {"left_rpc", left.source},
                          {"right_rpc", right.source},
                          {"left_date", DateOf(q.left_image)},
                          {"right_date", DateOf(q.right_image)},
                          {"files", files},
                          {"height_range_source", result.height_range_source},
                          {"pointing_correction", RecordToJson(result.pointing)}};
  result.json = (dir / "rectification.json").string();
  WriteRectificationJson(result.json, r, extra);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace satstereo
