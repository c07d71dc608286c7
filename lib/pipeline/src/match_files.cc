#include "satstereo/pipeline/match_files.h"

#include <array>
#include <cmath>
#include <functional>
#include <vector>

#include "satstereo/core/concurrent_tasks.h"
#include "satstereo/core/error.h"
#include "satstereo/core/outputs_and_inputs.h"
#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/sgm/opencv_sgbm.h"

namespace satstereo {

namespace {

// A rectified image at its native depth, widened to 16 bits (exact for 8- and 16-bit data), and the
// validity mask from its nodata value when it has one.
struct MatchImage {
  Image<std::uint16_t> pixels;
  Image<std::uint8_t> valid;  // empty when the image has no nodata value
  std::optional<std::array<double, 6>> geotransform;
  std::string crs;
};

MatchImage ReadMatchImage(const std::string& path) {
  const RasterDataset raster(path);
  MatchImage m;
  const PixelType type = raster.pixel_type(1);
  if (type == PixelType::kUInt8) {
    const Image<std::uint8_t> narrow = raster.Read<std::uint8_t>(1);
    m.pixels.Reset(narrow.width(), narrow.height());
    for (int y = 0; y < narrow.height(); ++y) {
      for (int x = 0; x < narrow.width(); ++x) m.pixels.view()(x, y) = narrow.view()(x, y);
    }
  } else if (type == PixelType::kUInt16) {
    m.pixels = raster.Read<std::uint16_t>(1);
  } else {
    throw Error(ErrorCategory::kInvalidInput, path + ": " + EnumName(type) +
                                                  " pixels; matching takes 8- or 16-bit unsigned images (convert "
                                                  "with gdal_translate -ot UInt16, choosing the scaling yourself)");
  }
  if (const auto nodata = raster.nodata(1)) {
    m.valid = Image<std::uint8_t>(m.pixels.width(), m.pixels.height(), 1);
    for (int y = 0; y < m.pixels.height(); ++y) {
      for (int x = 0; x < m.pixels.width(); ++x) m.valid.view()(x, y) = m.pixels.view()(x, y) != *nodata;
    }
  }
  m.geotransform = raster.geotransform();
  m.crs = raster.crs_wkt();
  return m;
}

Image<std::uint8_t> ReadLabels(const std::string& path, int width, int height) {
  const RasterDataset raster(path);
  if (raster.pixel_type(1) != PixelType::kUInt8) {
    throw Error(ErrorCategory::kInvalidInput, path + ": labels must be 8-bit (US3D class codes)");
  }
  Image<std::uint8_t> labels = raster.Read<std::uint8_t>(1);
  if (labels.width() != width || labels.height() != height) {
    throw Error(ErrorCategory::kInvalidInput, path + ": the label image is not the left image's size");
  }
  return labels;
}

std::string ConfidencePathBeside(const std::string& out) {
  const std::string stem = out.size() > 4 && out.substr(out.size() - 4) == ".tif" ? out.substr(0, out.size() - 4) : out;
  return stem + "_confidence.tif";
}

// The three rasters, side by side (they are independent), with the left image's georeferencing.
void WriteMaps(const MatchFilesResult& r, const MatchImage& left, const DisparityMaps& maps) {
  GeoReference geo;
  if (left.geotransform) geo.geotransform = *left.geotransform;
  geo.crs = left.crs;
  GeoTiffOptions options;
  options.nodata = std::nan("");
  options.metadata = {
      {"SATSTEREO_DISPARITY_CONVENTION", "x_right = x_left - d"},
      {"SATSTEREO_DISPARITY_RANGE", std::to_string(r.min_disparity) + " " + std::to_string(r.max_disparity)}};
  GeoTiffOptions confidence_options;
  confidence_options.metadata = {
      {"SATSTEREO_CONFIDENCE", "(second - best) / second of the aggregated costs; 0 invalid, -1 filled"}};
  std::vector<std::function<void()>> writes = {
      [&] { WriteGeoTiff<float>(r.disparity, ImageView<const float>(maps.left.view()), geo, options); },
      [&] {
        WriteGeoTiff<float>(r.confidence, ImageView<const float>(maps.confidence.view()), geo, confidence_options);
      }};
  if (!r.right_disparity.empty()) {
    writes.push_back(
        [&] { WriteGeoTiff<float>(r.right_disparity, ImageView<const float>(maps.right.view()), geo, options); });
  }
  RunConcurrently(writes);
}

}  // namespace

bool MatchFilesRequest::Check(std::string* why) const {
  if (left_image.empty() || right_image.empty()) return CheckFailed(why, "a left and a right image are needed");
  if (disparity.empty()) return CheckFailed(why, "the disparity's output path is needed");
  if (!opencv_sgbm && sgm.aggregation == Aggregation::kMgm && sgm.paths == 16) {
    return CheckFailed(why, "MGM runs 4 or 8 directions");
  }
  std::string sub;
  if (!sgm.Check(&sub)) return CheckFailed(why, sub);
  if (wls && !wls_options.Check(&sub)) return CheckFailed(why, sub);
  return true;
}

MatchFilesResult MatchFiles(const MatchFilesRequest& q, const Progress& progress) {
  if (std::string why; !q.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "match: " + why);
  MatchFilesResult r;
  r.disparity = q.disparity;
  r.confidence = q.confidence.empty() ? ConfidencePathBeside(q.disparity) : q.confidence;
  r.right_disparity = q.right_disparity;
  r.method = q.opencv_sgbm ? "opencv-sgbm" : EnumName(q.sgm.aggregation);
  r.min_disparity = q.sgm.min_disparity;
  r.max_disparity = q.sgm.max_disparity;
  CheckOutputsSpareInputs({r.disparity, r.confidence, r.right_disparity}, {q.left_image, q.right_image, q.left_labels});

  const MatchImage left = ReadMatchImage(q.left_image);
  const MatchImage right = ReadMatchImage(q.right_image);
  if (left.pixels.width() != right.pixels.width() || left.pixels.height() != right.pixels.height()) {
    throw Error(ErrorCategory::kInvalidInput,
                q.left_image + " and " + q.right_image + " differ in size: match takes a rectified pair");
  }
  Image<std::uint8_t> labels;
  SemanticPrior prior;
  if (!q.left_labels.empty()) {
    labels = ReadLabels(q.left_labels, left.pixels.width(), left.pixels.height());
    prior.labels = labels.view();
    prior.water_invalid = !q.match_water;
  }
  DisparityMaps maps;
  if (q.opencv_sgbm) {
    OpenCvSgbmOptions cv;
    cv.min_disparity = q.sgm.min_disparity;
    cv.max_disparity = q.sgm.max_disparity;
    maps = MatchOpenCvSgbm(left.pixels.view(), right.pixels.view(), cv);
  } else {
    maps = MatchStereo(left.pixels.view(), right.pixels.view(), q.sgm, left.valid.view(), right.valid.view(), progress,
                       nullptr, q.left_labels.empty() ? nullptr : &prior);
  }
  r.matching = maps.summary;
  if (q.wls) {
    r.wls =
        ApplyWls(left.pixels.view(), q.sgm.min_disparity, q.sgm.max_disparity, q.wls_options, &maps, left.valid.view());
  }
  r.valid_pixels = r.matching.valid_pixels + (r.wls ? r.wls->filled_pixels : 0);
  WriteMaps(r, left, maps);
  return r;
}

}  // namespace satstereo
