#pragma once

// Relative pointing correction of a rectified pair (s2p's "pointing error" step, de Franchis et al.
// 2014): RPCs of two images are each a few pixels off; on a tile the residual is a shift, which shows
// as vertical parallax of real matches after rectification. SIFT matches (OpenCV) filtered by the
// epipolar constraint measure it; the right map is shifted vertically to cancel it.

#include <cstdint>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/core/schema.h"
#include "satstereo/rectify/rectification.h"

namespace satstereo {

// The margin of its neighbours each SIFT block is seen with (SiftMatchOptions::block_px).
inline constexpr int kSiftBlockMarginPx = 32;

struct SiftMatchOptions {
  int max_features = 6000;
  double ratio = 0.8;                 // Lowe's ratio test
  double epipolar_threshold_px = 10;  // |v_right - v_left| accepted before the correction
  int min_matches = 12;               // fewer: no correction, and the report says so
  // The heights' SIFT (RectifyTile without a height range, on the unrectified images) runs on images
  // box-averaged by this factor. OpenCV's SIFT doubles its input first, so at 2 its finest octave is
  // still the images' own pixels, with a quarter of the memory and of the work.
  int heights_downsample = 2;
  // SIFT runs on blocks of at most this side, each seen with kSiftBlockMarginPx of its neighbours
  // around it (the keypoints found there are the neighbours'): its pyramid of floats at twice the
  // resolution holds about 235 bytes per pixel it sees, 440 MiB on a whole crop of 1.9 Mpx. 0: whole
  // images.
  int block_px = 768;
  bool Check(std::string* why) const;
};

// SIFT matches between two rectified crops (8- or 16-bit samples, stretched to 8 bits for the
// detector between the 0.5 and 99.5 percentiles of the valid pixels), Lowe's ratio test, then
// |v_right - v_left| < epipolar_threshold_px. Coordinates: x1, y1 left crop, x2, y2 right crop, pixel
// centres at integers (corrected for OpenCV 4.6 SIFT's quarter-pixel bias).
std::vector<PointMatch> SiftMatches(ImageView<const std::uint16_t> left, ImageView<const std::uint8_t> left_mask,
                                    ImageView<const std::uint16_t> right, ImageView<const std::uint8_t> right_mask,
                                    const SiftMatchOptions& options = {});

struct PointingCorrection {
  bool applied = false;
  int matches = 0;                                     // SIFT matches after the epipolar filter
  int inliers = 0;                                     // within 1 px of the shift found
  double shift_px = 0;                                 // vertical shift subtracted from the right rectified coordinates
  double before_median_abs_px = 0, before_rms_px = 0;  // |v_right - v_left| of the inliers
  double after_median_abs_px = 0, after_rms_px = 0;
  std::string note;          // why it was not applied, when it was not
  std::string matches_from;  // where the matches came from (set by whoever found them)

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"applied", "", 0, 0, "the right image was shifted"}, o.applied);
    visit(Field{"matches", "", 0, 0, "SIFT matches after the epipolar filter"}, o.matches);
    visit(Field{"inliers", "", 0, 0, "within 1 px of the shift found"}, o.inliers);
    visit(Field{"shift_px", "px", 0, 0, "vertical shift subtracted from the right rectified coordinates"}, o.shift_px);
    visit(Field{"before_median_abs_px", "px", 0, 0, "median |v_right - v_left| of the inliers before"},
          o.before_median_abs_px);
    visit(Field{"before_rms_px", "px", 0, 0, "their RMS before"}, o.before_rms_px);
    visit(Field{"after_median_abs_px", "px", 0, 0, "median after"}, o.after_median_abs_px);
    visit(Field{"after_rms_px", "px", 0, 0, "RMS after"}, o.after_rms_px);
    visit(Field{"note", "", 0, 0, "why it was not applied, when it was not"}, o.note);
    visit(Field{"matches_from", "", 0, 0, "where the matches came from"}, o.matches_from);
  }
};

// Whether the matches (rectified coordinates) support one vertical shift: at least `min_matches` of
// them, and at least half, within 1 px of their median vertical parallax (CorrectPointing's inliers).
bool MatchesAgreeOnOneShift(const std::vector<PointMatch>& matches, int min_matches);

// Measures the vertical parallax of the matches and, with at least min_matches, shifts `rect`'s
// right map to cancel its median (refined on the inliers). Matches are updated to the new map.
PointingCorrection CorrectPointing(Rectification* rect, std::vector<PointMatch>* matches,
                                   const SiftMatchOptions& options = {});

// The disparity range of matches (x1 - x2): the [lower, upper] percentiles, widened by margin_px.
// Returns false with fewer than `min_matches`.
bool DisparityRangeOfMatches(const std::vector<PointMatch>& matches, double lower_percent, double upper_percent,
                             double margin_px, int min_matches, int* min_disparity, int* max_disparity);

}  // namespace satstereo
