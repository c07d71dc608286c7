#include "satstereo/rectify/rectify_files.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "satstereo/core/error.h"
#include "satstereo/geo/geoid.h"
#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/image_metadata.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rectify/ground_truth_disparity.h"
#include "satstereo/rectify/rectification_json.h"
#include "satstereo/rectify/resample.h"

namespace satstereo {

namespace {

// The left-image window of a lon/lat box at height h: the bounding box of its projected corners
// and edge midpoints, clipped to the image.
TileWindow WindowOfAoi(const RpcModel& rpc, const LonLatBox& box, double h, int width, int height,
                       const std::string& image) {
  if (!(box.min_lon < box.max_lon && box.min_lat < box.max_lat)) {
    throw Error(ErrorCategory::kInvalidInput, "rectify: the AOI is empty or inverted");
  }
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (double u : {0.0, 0.5, 1.0}) {
    for (double v : {0.0, 0.5, 1.0}) {
      const ImagePoint p =
          rpc.Project(box.min_lon + u * (box.max_lon - box.min_lon), box.min_lat + v * (box.max_lat - box.min_lat), h);
      x0 = std::min(x0, p.col);
      x1 = std::max(x1, p.col);
      y0 = std::min(y0, p.row);
      y1 = std::max(y1, p.row);
    }
  }
  const int ax = std::max(0, static_cast<int>(std::floor(x0))), ay = std::max(0, static_cast<int>(std::floor(y0)));
  const int bx = std::min(width, static_cast<int>(std::ceil(x1)) + 1);
  const int by = std::min(height, static_cast<int>(std::ceil(y1)) + 1);
  if (bx - ax < 8 || by - ay < 8) throw Error(ErrorCategory::kNoOverlap, image + ": the AOI is not in the image");
  return TileWindow{ax, ay, bx - ax, by - ay};
}

std::string DateOf(const std::string& path) {
  const ImageMetadata m = ReadImageMetadata(path);
  return m.acquisition_time ? m.acquisition_time->ToIso8601() : "";
}

// SIFT matches between the tile of the left image and the part of the right image it can map to,
// in the rectified coordinates of `rect` (epipolar-filtered there).
std::vector<PointMatch> SiftMatchesOfTile(const RasterDataset& left_image, const RasterDataset& right_image,
                                          const Rectification& rect, const SiftMatchOptions& options) {
  const TileWindow& t = rect.tile;
  // The right window: the rectified crop's corners and the range, back in the right image.
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (double u : {0.0, static_cast<double>(rect.width - 1)}) {
    for (double v : {0.0, static_cast<double>(rect.height - 1)}) {
      const Eigen::Vector2d p = rect.RectifiedToRight(u, v);
      x0 = std::min(x0, p.x());
      x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
    }
  }
  const int ax = std::clamp(static_cast<int>(std::floor(x0)) - 16, 0, right_image.width());
  const int ay = std::clamp(static_cast<int>(std::floor(y0)) - 16, 0, right_image.height());
  const int bx = std::clamp(static_cast<int>(std::ceil(x1)) + 16, 0, right_image.width());
  const int by = std::clamp(static_cast<int>(std::ceil(y1)) + 16, 0, right_image.height());
  if (bx - ax < 16 || by - ay < 16) return {};
  const Image<std::uint16_t> l = left_image.ReadAs<std::uint16_t>(1, PixelWindow{t.x, t.y, t.width, t.height});
  const Image<std::uint16_t> r = right_image.ReadAs<std::uint16_t>(1, PixelWindow{ax, ay, bx - ax, by - ay});
  SiftMatchOptions raw = options;
  raw.epipolar_threshold_px = 1e9;  // unrectified: the filter runs in rectified coordinates below
  std::vector<PointMatch> out;
  for (PointMatch m : SiftMatches(l.view(), {}, r.view(), {}, raw)) {
    const Eigen::Vector2d a = rect.LeftToRectified(m.x1 + t.x, m.y1 + t.y);
    const Eigen::Vector2d b = rect.RightToRectified(m.x2 + ax, m.y2 + ay);
    if (std::abs(b.y() - a.y()) >= options.epipolar_threshold_px) continue;
    out.push_back({a.x(), a.y(), b.x(), b.y(), 0});
  }
  return out;
}

}  // namespace

RectifyFilesResult RectifyFiles(const RectifyFilesRequest& q, const std::string& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  const RasterDataset left_image(q.left_image), right_image(q.right_image);
  const RpcModel left = ReadRpc(q.left_image, q.left_rpc), right = ReadRpc(q.right_image, q.right_rpc);
  double min_h = q.min_h, max_h = q.max_h;
  RectifyFilesResult result;
  result.height_range_source = "given";
  TileWindow tile;
  if (q.window) {
    tile = *q.window;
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
  const bool from_sift = !q.has_height_range && q.dem.empty();
  if (from_sift) {
    // No heights known: the maps from the RPC's whole height range; the disparity range from SIFT below.
    min_h = left.height_off - left.height_scale;
    max_h = left.height_off + left.height_scale;
    result.height_range_source = "SIFT";
  } else if (!q.has_height_range) {
    const DsmSurface dem(q.dem);
    std::unique_ptr<GeoidGrid> geoid;
    if (!q.geoid.empty()) geoid = std::make_unique<GeoidGrid>(q.geoid);
    const DemHeightRange range = HeightRangeFromDem(left, tile, dem, geoid.get(), q.dem_margin_m);
    min_h = range.min_h_m;
    max_h = range.max_h_m;
    char text[96];
    std::snprintf(text, sizeof(text), ", %d samples, margin %.1f m", range.samples, q.dem_margin_m);
    result.height_range_source = "DEM " + q.dem + (q.geoid.empty() ? "" : " + geoid " + q.geoid) + text;
  }
  RectifyOptions options = q.options;
  if (from_sift) options.max_disparities = 1 << 30;  // the RPC's range only shapes the maps
  result.rect =
      ComputeRectification(left, right, tile, min_h, max_h, options, right_image.width(), right_image.height());
  Rectification& r = result.rect;
  if (from_sift) {
    // Heights of the SIFT matches that agree on the vertical parallax (the relative pointing error
    // is one shift on a tile; a false match lands anywhere within the epipolar band).
    std::vector<PointMatch> matches = SiftMatchesOfTile(left_image, right_image, r, q.sift);
    std::vector<double> dv;
    for (const PointMatch& m : matches) dv.push_back(m.y2 - m.y1);
    std::vector<double> sorted = dv;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted.empty() ? 0 : sorted[sorted.size() / 2];
    std::vector<double> heights;
    const double h0 = min_h, h1 = max_h;
    for (std::size_t k = 0; k < matches.size(); ++k) {
      if (std::abs(dv[k] - median) >= 1.5) continue;
      const PointMatch& m = matches[k];
      // The disparity of this left pixel at the two ends of the RPC's range: heights are linear in it.
      const Eigen::Vector2d p = r.RectifiedToLeft(m.x1, m.y1);
      double disparity[2];
      for (int e = 0; e < 2; ++e) {
        const double h = e == 0 ? h0 : h1;
        double lon, lat;
        left.Localize(p.x(), p.y(), h, &lon, &lat);
        const ImagePoint q2 = right.Project(lon, lat, h);
        disparity[e] = m.x1 - r.RightToRectified(q2.col, q2.row).x();
      }
      if (std::abs(disparity[1] - disparity[0]) < 1e-9) continue;
      heights.push_back(h0 + (m.x1 - m.x2 - disparity[0]) / (disparity[1] - disparity[0]) * (h1 - h0));
    }
    if (static_cast<int>(heights.size()) < q.sift.min_matches) {
      throw Error(ErrorCategory::kNoOverlap, "rectify: only " + std::to_string(heights.size()) +
                                                 " consistent SIFT matches between the tile and the right image "
                                                 "(clouds, water, no texture?): give a height range or a DEM");
    }
    std::sort(heights.begin(), heights.end());
    auto at = [&](double f) {
      return heights[std::min(heights.size() - 1, static_cast<std::size_t>(f * heights.size()))];
    };
    min_h = at(0.01) - q.dem_margin_m;
    max_h = at(0.99) + q.dem_margin_m;
    char text[160];
    std::snprintf(text, sizeof(text), "SIFT: %zu consistent matches of %zu, heights p1 - p99 with a margin of %.1f m",
                  heights.size(), matches.size(), q.dem_margin_m);
    result.height_range_source = text;
    result.rect =
        ComputeRectification(left, right, tile, min_h, max_h, q.options, right_image.width(), right_image.height());
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw Error(ErrorCategory::kIo, out_dir + ": cannot create the output folder: " + ec.message());
  const std::filesystem::path dir(out_dir);
  GeoTiffOptions plain;
  plain.cloud_optimized = false;
  GeoTiffOptions pixels = plain;
  pixels.nodata = 0;
  GeoReference none;
  Image<std::uint8_t> left_mask, right_mask;
  const Image<std::uint16_t> l = ResampleBicubic(left_image, r.left_map, r.width, r.height, &left_mask);
  Image<std::uint16_t> rr = ResampleBicubic(right_image, r.right_map, r.right_width, r.right_height, &right_mask);
  if (q.correct_pointing) {
    std::vector<PointMatch> matches = SiftMatches(l.view(), left_mask.view(), rr.view(), right_mask.view(), q.sift);
    result.pointing = CorrectPointing(&r, &matches, q.sift);
    if (result.pointing.applied)
      rr = ResampleBicubic(right_image, r.right_map, r.right_width, r.right_height, &right_mask);
  } else {
    result.pointing.note = "not asked for";
  }
  WriteGeoTiff<std::uint16_t>((dir / "left.tif").string(), l.view(), none, pixels);
  WriteGeoTiff<std::uint16_t>((dir / "right.tif").string(), rr.view(), none, pixels);
  WriteGeoTiff<std::uint8_t>((dir / "left_mask.tif").string(), left_mask.view(), none, plain);
  WriteGeoTiff<std::uint8_t>((dir / "right_mask.tif").string(), right_mask.view(), none, plain);
  nlohmann::json files = {
      {"left", "left.tif"}, {"right", "right.tif"}, {"left_mask", "left_mask.tif"}, {"right_mask", "right_mask.tif"}};
  if (!q.left_labels.empty()) {
    const RasterDataset labels(q.left_labels);
    const Image<std::uint8_t> rl = ResampleNearest(labels, r.left_map, r.width, r.height);
    WriteGeoTiff<std::uint8_t>((dir / "left_labels.tif").string(), rl.view(), none, plain);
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
  nlohmann::json extra = {
      {"left_image", q.left_image},
      {"right_image", q.right_image},
      {"left_rpc", left.source},
      {"right_rpc", right.source},
      {"left_date", DateOf(q.left_image)},
      {"right_date", DateOf(q.right_image)},
      {"files", files},
      {"height_range_source", result.height_range_source},
      {"pointing_correction",
       {{"applied", result.pointing.applied},
        {"sift_matches", result.pointing.matches},
        {"inliers", result.pointing.inliers},
        {"vertical_shift_px", result.pointing.shift_px},
        {"before_px", {{"median_abs", result.pointing.before_median_abs_px}, {"rms", result.pointing.before_rms_px}}},
        {"after_px", {{"median_abs", result.pointing.after_median_abs_px}, {"rms", result.pointing.after_rms_px}}},
        {"note", result.pointing.note}}}};
  result.json = (dir / "rectification.json").string();
  WriteRectificationJson(result.json, r, extra);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace satstereo
