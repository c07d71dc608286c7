#pragma once

#include <optional>
#include <string>

#include "satstereo/rectify/pointing_correction.h"
#include "satstereo/rectify/rectification.h"

namespace satstereo {

// A geographic box (degrees).
struct LonLatBox {
  double min_lon = 0, min_lat = 0, max_lon = 0, max_lat = 0;
};

struct RectifyFilesRequest {
  std::string left_image, right_image;
  std::string left_rpc, right_rpc;    // external RPC files, or "" for the images' own
  std::optional<PixelWindow> window;  // of the left image; or
  std::optional<LonLatBox> aoi;       // projected into the left image at the middle height
  // Ellipsoidal height range of the tile: given (has_height_range), else from a DEM, else from the
  // heights of SIFT matches (the 1st to 99th percentile of those that agree on the vertical
  // parallax); dem_margin_m widens the last two.
  bool has_height_range = true;
  double min_h = 0, max_h = 0;
  std::string dem;    // used when has_height_range is false
  std::string geoid;  // the DEM's heights are above this geoid (e.g. EGM96 for SRTM)
  double dem_margin_m = 30;
  std::string left_labels;       // optional, resampled with the nearest pixel
  std::string ground_truth_dsm;  // optional: writes the ground-truth disparity from this DSM
  RectifyOptions options;
  // Relative pointing correction from SIFT matches of the rectified crops (see pointing_correction.h).
  bool correct_pointing = true;
  SiftMatchOptions sift;
};

struct RectifyFilesResult {
  Rectification rect;
  std::string height_range_source;  // "given" or "DEM <file> (+ geoid <file>)"
  PointingCorrection pointing;
  std::string json;  // path of rectification.json
  double seconds = 0;
};

// Rectifies the tile and writes into out_dir (created if missing): left.tif, right.tif (native
// depth, UInt16, nodata 0 outside the source image; one size), left_mask.tif, right_mask.tif (255 = valid),
// left_labels.tif (with labels), gt_disparity.tif (band 1 the disparity, band 2 the vertical
// parallax; with a DSM), and rectification.json last, with the maps, the range, the residuals, the
// pointing correction (before / after figures, or why it was not applied), the file names, the
// acquisition dates and the RPC sources. Error categories as ComputeRectification,
// plus kIo for files and kMissingRpc for images without RPC.
RectifyFilesResult RectifyFiles(const RectifyFilesRequest& request, const std::string& out_dir);

}  // namespace satstereo
