#pragma once

// Everything `satstereo dsm` can be told, as one JSON document (README "Pipeline configuration"
// documents every key). Unknown keys are errors naming the key; the effective configuration (every
// key, defaults filled in) is saved next to the outputs.

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/mvs/flat_regions.h"
#include "satstereo/mvs/fusion.h"
#include "satstereo/mvs/label_consistency.h"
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
  // Intensity-adaptive P2 (Hirschmüller 2008: P2 / (1 + |dI| / gamma), so disparity jumps are cheap
  // at image edges), gamma in multiples of the left tile's median horizontal step (intensity_step.h),
  // which makes it independent of bit depth and gain; 0 keeps P2 constant. A roof edge is where the
  // image changes, so the jump lands there instead of a wall's width beyond. 12-view synthetic city,
  // 6 pairs, holes filled: completeness 79.9 -> 82.4 %, combined mIoU 0.831 -> 0.847; ZY-3 MAE
  // 0.752 / 0.910 -> 0.764 / 0.903 m; Pléiades against s2p 0.197 -> 0.196 m. 2 x the step was worse
  // on the city (gamma 20 native: 81.2 %), 4 - 9 x about the same.
  double p2_gamma = 6.0;
  // Intensity subpixel refinement (0: off). Off by default: on the ZY-3 triple views it raised the
  // MAE from 1.32 to 1.77 m (views 20+ degrees apart do not share intensities to a tenth of a pixel).
  int refine_radius = 0;
  // Median filter of the disparities over (2 r + 1)^2 pixels (s2p's MGM does 3 x 3). Measured with
  // census 9 x 7, radius 0 / 1 / 2: ZY-3 block 0066 MAE 1.27 / 1.09 / 0.96 m; 12-view synthetic city
  // median |dZ| 0.235 / 0.202 / 0.201 m at the same completeness and combined mIoU; Pléiades ROI
  // against s2p's DSM 0.375 / 0.268 / 0.230 m. With census 5 x 5, 3 beats 2 on all three (ZY-3 0067
  // 0.97 -> 0.91 m, synthetic 0.187 -> 0.175 m, Pléiades 0.199 -> 0.197 m). Radius 4 with uniqueness
  // 20 % (both below) against 3 with 15 %, measured with the adaptive P2 and the height support: ZY-3
  // MAE 0.725 / 0.870 -> 0.701 / 0.832 m (radius 4 alone 0.707 / 0.853, 5 alone 0.711 / 0.854);
  // synthetic city, 6 pairs, holes filled: 0.155 -> 0.148 m, completeness 83.6 -> 84.0 %, combined
  // mIoU 0.847 -> 0.840; Pléiades against s2p 0.192 -> 0.207 m, coverage 97.1 -> 96.6 %.
  int median_radius = 4;
  double lr_max_difference_px = 1.0;
  // The winner must beat every disparity outside its +-1 neighbourhood by this percentage (see
  // median_radius for the move from 15 to 20).
  int uniqueness_percent = 20;
  // The uniqueness of a run of many_pairs pairs or more: the median of many pairs votes out what a
  // looser uniqueness lets through, and their points fill what it would reject. 12-view city, holes
  // filled (the semantic fusion on): 10 pairs, 20 / 15 / 10 / 5 %: completeness 88.2 / 88.3 / 88.6
  // / 87.3 % (5 %: the water's median moves 3 m), combined mIoU 0.896 / 0.900 / 0.904 / 0.904; 6
  // pairs 87.2 -> 87.6 %, 0.860 -> 0.872; 3 pairs 84.5 % either way, 0.845 -> 0.858. The ZY-3 triple
  // views (3 pairs) want 20: MAE 0.701 / 0.832 m, with 10 % 0.755 / 0.887 m.
  int uniqueness_percent_many_pairs = 10;
  int many_pairs = 6;
  int speckle_max_size = 100;
  // The most one strip of the matcher may use (SgmOptions::strip_memory_mb), in MiB: a job with a
  // wider crop or range matches in shorter strips, so that a worker's memory is bounded by the tile
  // and not by the AOI's relief. 0: strips of 256 rows whatever they hold.
  int strip_memory_mb = 256;
  // The labels as a matching prior (when label images are given; sgm.h SemanticPrior: the census of
  // a pixel counts only neighbours of its own label). Off by default: on the 12-view synthetic city
  // (10 pairs, holes filled; scripts/measure_pipeline.sh, with the fusion's ground filter) it lowers
  // completeness from 86.3 to 85.4 % and the combined mIoU from 0.872 to 0.855; buildings within
  // 1 m 94.5 -> 90.7 %, trees 46.7 -> 48.0 %. The labels ride along with the points either way.
  bool use_labels = false;
  // Two more parts of the prior, off: water made unmatched (its cells then lose their label:
  // combined mIoU 0.622, completeness 83.6 %) and P1 + 1 for jumps across label boundaries
  // (buildings 87.6 %; without it 90.7 %).
  bool prior_water_invalid = false;
  bool prior_relax_boundaries = false;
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
  // With label images: each pair's building points (6) checked against the other views' labels
  // (label_consistency.h), before fusion. 12-view city, 10 pairs (with the canopy quantile): ground
  // within 1 m 88.9 -> 90.4 %, buildings 94.5 -> 93.8 %, completeness 87.0 -> 87.7 %, combined mIoU
  // 0.882 -> 0.896; 3 % of the building points dropped, 4 s on 2 cores. min_agreement 0.8: 87.6 %
  // (buildings 94.2); 1.0: 87.5 % (92.3); the nearest pixel alone instead of the four around the
  // projection: 87.7 % at 0.8 but buildings 93.4 %, and 6.7 % of the true-disparity points dropped on
  // the 5-view city of the mvs tests (1.7 % with the four).
  LabelConsistencyOptions label_consistency = [] {
    LabelConsistencyOptions o;
    o.labels = {6};
    return o;
  }();
  // Labels by the confidence-weighted vote (12-view synthetic city, holes filled: combined mIoU 0.838 ->
  // 0.845 with 6 pairs, 0.873 -> 0.886 with 10), and holes up to 40 cells (20 m at 0.5 m) when hole
  // filling is asked for (fill_holes stays off: on the ZY-3 blocks the filled cells, mostly a lake,
  // raise the MAE from 0.73 / 0.87 to 0.76 / 1.08 m).
  // Heights from a 3 x 3 support below 6 points of a cell's own: ZY-3 MAE 0.764 / 0.903 -> 0.725 /
  // 0.870 m; Pléiades against s2p 0.196 -> 0.192 m; synthetic city (holes filled) 10 pairs: median
  // |dZ| 0.147 -> 0.135 m, completeness 80.9 -> 82.2 %, combined mIoU 0.886 -> 0.887; 6 pairs: 0.181 ->
  // 0.155 m, 82.4 -> 83.6 %, combined mIoU 0.847 either way.
  // The ground filter on label 2 (1 m above the terrain) and the height from the cell's label, 12-view
  // city (scripts/measure_pipeline.sh, registered): 10 pairs median |dZ| 0.131 -> 0.121 m, completeness
  // 82.2 -> 86.3 % (85.8 % with the filter alone; 2 m: 84.9 %, 3 m: 84.2 %), combined mIoU 0.880 ->
  // 0.872; 6 pairs 0.148 -> 0.139 m, 84.0 -> 85.7 %, 0.840 -> 0.837. Without label images (ZY-3,
  // Pléiades) nothing changes. Crowns from the 0.8 quantile of their tree points (canopy_labels 5),
  // same city, 10 pairs: trees within 1 m 46.7 -> 58.5 % (0.6: 52.1, 0.7: 56.4, 0.9: 57.7, 1.0: 53.3),
  // completeness 86.3 -> 87.0 %, combined mIoU 0.872 -> 0.882.
  FusionOptions fusion = [] {
    FusionOptions f;
    f.label_fusion = LabelFusion::kWeightedVote;
    f.support_below = 6;
    f.max_hole_cells = 40;
    f.ground_labels = {2};
    f.height_from_label = true;
    f.canopy_labels = {5};
    return f;
  }();
  // With label images: each water region (9) of the fused grid at its median height
  // (flat_regions.h). 12-view city, 10 pairs: water within 1 m 18.0 -> 41.4 %, bridges 88.8 ->
  // 88.2 %, completeness 87.7 -> 88.2 %, combined mIoU 0.896 either way; min_cells 100 / 1000 /
  // 4000: 88.2 % each.
  FlatRegionOptions flat_regions = [] {
    FlatRegionOptions o;
    o.labels = {9};
    return o;
  }();
  bool write_cloud = true;  // cloud.ply

  bool Check(std::string* why) const;
};

// Throws Error(kInvalidInput) naming `source` and the key for unknown keys and wrong types. Values are
// checked by Check() once the command line has been merged in (RunPipeline checks again).
PipelineConfig PipelineConfigFromJson(const nlohmann::json& json, const std::string& source);
nlohmann::json PipelineConfigToJson(const PipelineConfig& config);

}  // namespace satstereo
