#pragma once

// One tile of a pair rectified in memory, from the images and their RPCs to the crops the matcher
// takes: the height range (given, from a DEM, or from SIFT matches), the maps, the relative pointing
// correction, and the resampled crops, masks and labels. RectifyFiles writes the same to files; the
// pipeline keeps it in memory.

#include <cstdint>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/rectify/match_heights.h"
#include "satstereo/rectify/pointing_correction.h"
#include "satstereo/rectify/rectification.h"

namespace satstereo {

class DsmSurface;
class GeoidGrid;

struct TileRectifyRequest {
  PixelWindow tile;  // of the left image, inside it
  // Heights: the range given (has_height_range), else from `dem` (+ `geoid`), else from the heights
  // of SIFT matches (of those that agree on the vertical parallax and lie inside both RPCs' validity,
  // the 1st to 99th percentile); the margin widens the last two.
  bool has_height_range = true;
  double min_h = 0, max_h = 0;
  const DsmSurface* dem = nullptr;
  const GeoidGrid* geoid = nullptr;
  std::string dem_name, geoid_name;  // for the height-range source text
  double dem_margin_m = 30;
  RectifyOptions options;
  bool correct_pointing = true;
  SiftMatchOptions sift;
  const RasterDataset* left_labels = nullptr;  // optional, resampled with the nearest pixel
  // false: only the rectification and its heights (no crops, no pointing correction), e.g. to learn a
  // scene's height range.
  bool crops = true;
  // SIFT matches of this pair already found over the tile (RectifiedTile::image_matches of an earlier
  // call, full-image pixels): the pointing correction measures on them instead of matching the crops
  // again. The heights' own SIFT matches are reused the same way.
  const std::vector<PointMatch>* image_matches = nullptr;
};

struct RectifiedTile {
  Rectification rect;
  Image<std::uint16_t> left, right;           // native depth, 0 outside the source images
  Image<std::uint8_t> left_mask, right_mask;  // 255 = valid
  Image<std::uint8_t> left_labels;            // with a label image
  std::string height_range_source;            // "given", "DEM ...", "SIFT: ..."
  PointingCorrection pointing;
  // The SIFT matches of the heights, in full-image pixels (x1, y1 left image, x2, y2 right image),
  // and the heights of those that agree on the vertical parallax (sorted).
  std::vector<PointMatch> image_matches;
  std::vector<double> sift_heights;
};

// RobustHeightRange's options for the matches of an RPC pair: the heights both RPCs are valid at
// (height offset +- scale; the union when they do not overlap).
MatchHeightOptions RpcHeightValidity(const RpcModel& left, const RpcModel& right);

// Error categories as ComputeRectification, kNoOverlap when SIFT finds too few consistent matches to
// give the heights, kIo for unreadable pixels.
RectifiedTile RectifyTile(const RasterDataset& left_image, const RasterDataset& right_image, const RpcModel& left,
                          const RpcModel& right, const TileRectifyRequest& request);

}  // namespace satstereo
