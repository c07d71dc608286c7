#pragma once

// Everything `satstereo dsm` can be told, as one JSON document (README "Pipeline configuration"
// documents every key). Unknown keys are errors naming the key; the effective configuration (every
// key, defaults filled in) is saved next to the outputs.

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/mvs/fusion.h"
#include "satstereo/mvs/pair_selection.h"
#include "satstereo/mvs/triangulation.h"

namespace satstereo {

struct MatchingConfig {
  std::string method = "mgm";  // "sgm" or "mgm"
  // "census5x5", "census9x7", "ad" or "census9x7+ad". 5 x 5 with uniqueness 15 % (9 x 7 with 5 % before),
  // measured with median_radius 3: ZY-3 MAE 0.94 / 1.03 -> 0.75 / 0.91 m; Pléiades ROI against s2p's
  // DSM 0.229 -> 0.197 m; synthetic city median |dZ| 0.185 -> 0.175 m, combined mIoU 0.760 either way.
  // The smaller window blurs less across height edges; the stricter uniqueness drops the ambiguous
  // matches (water, uniform fields) that the 5 x 5 census alone lets through.
  std::string cost = "census5x5";
  int paths = 8;
  int p1 = 8, p2 = 48;
  // Intensity subpixel refinement (0: off). Off by default: on the ZY-3 triple views it raised the
  // MAE from 1.32 to 1.77 m (views 20+ degrees apart do not share intensities to a tenth of a pixel).
  int refine_radius = 0;
  // Median filter of the disparities over (2 r + 1)^2 pixels (s2p's MGM does 3 x 3). Measured with
  // census 9 x 7, radius 0 / 1 / 2: ZY-3 block 0066 MAE 1.27 / 1.09 / 0.96 m; 12-view synthetic city
  // median |dZ| 0.235 / 0.202 / 0.201 m at the same completeness and combined mIoU; Pléiades ROI
  // against s2p's DSM 0.375 / 0.268 / 0.230 m. With census 5 x 5, 3 beats 2 on all three (ZY-3 0067
  // 0.97 -> 0.91 m, synthetic 0.187 -> 0.175 m, Pléiades 0.199 -> 0.197 m).
  int median_radius = 3;
  double lr_max_difference_px = 1.0;
  int uniqueness_percent = 15;
  int speckle_max_size = 100;
  // The labels as a matching prior (when label images are given). Off by default: on the 12-view
  // synthetic city it lowers completeness from 77.9 to 76.5 % and the combined mIoU from 0.76 to 0.63
  // (scripts/measure_pipeline.sh; 75.6 -> 62.8 % with the earlier census 9 x 7 defaults); the labels
  // ride along with the points either way.
  bool use_labels = false;
};

struct PipelineConfig {
  std::vector<std::string> images;  // IMAGE or IMAGE:RPCFILE
  std::vector<std::string> labels;  // one per image (US3D codes), or none
  // The AOI: lon/lat box, or UTM box (in `utm_epsg`, else the zone of its centre must be given), or
  // neither: the images' common footprint.
  std::optional<std::array<double, 4>> aoi_lonlat;  // lon_min lat_min lon_max lat_max
  std::optional<std::array<double, 4>> aoi_utm;     // e_min n_min e_max n_max
  int utm_epsg = 0;                                 // output CRS (326zz / 327zz); 0: the AOI centre's zone
  double resolution_m = 0;                          // grid cell; 0: the first image's GSD at the AOI centre, to 0.1 m
  // Heights: the range given, else a DEM (+ geoid), else per tile from SIFT matches.
  std::optional<std::array<double, 2>> height_range;
  std::string dem, geoid;
  double height_margin_m = 20;  // added to DEM or SIFT heights
  // Pairs: the given list of image index pairs, else pair selection with these options.
  std::vector<std::array<int, 2>> pairs;
  PairSelectionOptions selection;
  int tile_size_px = 0;         // tile side in pixels of the images' GSD; 0: from the memory budget, at most 768
  int tile_overlap_px = 32;     // each tile is matched with this margin; points are kept in its core
  int memory_budget_mb = 4096;  // for the matcher's volumes of the tiles in flight
  int threads = 0;              // 0: all
  bool pointing_correction = true;
  MatchingConfig matching;
  TriangulationOptions triangulation;
  FusionOptions fusion;
  bool write_cloud = true;  // cloud.ply

  bool Check(std::string* why) const;
};

// Throws Error(kInvalidInput) naming `source` and the key for unknown keys and wrong types. Values are
// checked by Check() once the command line has been merged in (RunPipeline checks again).
PipelineConfig PipelineConfigFromJson(const nlohmann::json& json, const std::string& source);
nlohmann::json PipelineConfigToJson(const PipelineConfig& config);

}  // namespace satstereo
