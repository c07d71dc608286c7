#pragma once

// `satstereo match` as a library call: a rectified pair of image files matched (SGM or MGM, or
// OpenCV's StereoSGBM as the baseline), optionally WLS-filtered and with a label prior, into a
// disparity GeoTIFF and its confidence (and the right disparity), keeping the left image's
// georeferencing.

#include <array>
#include <optional>
#include <string>
#include <tuple>

#include "satstereo/core/progress.h"
#include "satstereo/core/schema.h"
#include "satstereo/sgm/sgm.h"
#include "satstereo/sgm/wls_filter.h"

namespace satstereo {

struct MatchFilesRequest {
  // 8- or 16-bit unsigned, one size; a nodata value makes a validity mask (no-data pixels are never
  // matched and come out NaN).
  std::string left_image, right_image;
  std::string disparity;        // the left disparity: Float32, NaN invalid, x_right = x_left - d
  std::string confidence;       // "": beside `disparity`, with _confidence.tif
  std::string right_disparity;  // optional: the right disparity (integer, from the same costs)
  std::string left_labels;      // optional, 8-bit US3D codes: water invalid, label-aware census
  bool match_water = false;     // with labels: water matched like any surface
  bool opencv_sgbm = false;     // OpenCV's StereoSGBM (MODE_HH) over sgm's range instead of SGM / MGM
  SgmOptions sgm;               // the range in min_disparity / max_disparity
  bool wls = false;             // edge-aware WLS filtering (OpenCV ximgproc)
  WlsOptions wls_options;

  // The paths and the options (a confidence path filled in by MatchFiles is not needed here).
  bool Check(std::string* why) const;
};

struct MatchFilesResult {
  std::string disparity, confidence, right_disparity;  // the files written
  std::string method;                                  // sgm, mgm or opencv-sgbm
  int min_disparity = 0, max_disparity = 0;
  std::int64_t valid_pixels = 0;  // finite in the disparity written (WLS's filling included)
  MatchSummary matching;
  std::optional<WlsSummary> wls;  // with wls

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"disparity", "", 0, 0, "the left disparity's file"}, o.disparity);
    visit(Field{"confidence", "", 0, 0, "its confidence's"}, o.confidence);
    visit(Field{"right_disparity", "", 0, 0, "the right disparity's, or empty"}, o.right_disparity);
    visit(Field{"method", "", 0, 0, "sgm, mgm or opencv-sgbm"}, o.method);
    auto range = std::tie(o.min_disparity, o.max_disparity);
    visit(Field{"disparity_range", "px", 0, 0, "[min, max], inclusive"}, range);
    visit(Field{"valid_pixels", "px", 0, 0, "finite in the disparity written (WLS's filling included)"},
          o.valid_pixels);
    visit(Field{"matching", "", 0, 0, "what the matcher did"}, o.matching);
    visit(Field{"wls", "", 0, 0, "what WLS did; null without it"}, o.wls);
  }
};

// Errors: kInvalidInput (options, pixel types, sizes, labels), kIo (reading, writing; an output that
// is an input), kCancelled (progress).
MatchFilesResult MatchFiles(const MatchFilesRequest& request, const Progress& progress = {});

}  // namespace satstereo
