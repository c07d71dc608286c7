#pragma once

// Everything `satstereo dsm` can be told, as one JSON document: the fields of PipelineConfig and of
// its sections (the README's table of keys is generated from them: `satstereo config --markdown`).
// Unknown keys are errors naming the key; the effective configuration (every key, defaults filled
// in) is saved next to the outputs. docs/tuning.md has the measurements that chose the defaults.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/mvs/flat_regions.h"
#include "satstereo/mvs/fusion.h"
#include "satstereo/mvs/label_consistency.h"
#include "satstereo/mvs/pair_selection.h"
#include "satstereo/mvs/triangulation.h"
#include "satstereo/sgm/sgm.h"

namespace satstereo {

// The matcher's settings of a run: SgmOptions (the pipeline's defaults: SgmOptions::Satellite()) but
// for the fields each job sets for itself, and what only the pipeline adds. In JSON, one "matching"
// object holds both.
struct MatchingConfig {
  SgmOptions sgm = SgmOptions::Satellite();
  // P2's intensity adaptation in multiples of the left tile's median horizontal step
  // (intensity_step.h), which makes it independent of bit depth and gain; each job converts it to
  // SgmOptions::p2_gamma in grey levels.
  double p2_gamma = 6.0;
  int uniqueness_percent_many_pairs = 10, many_pairs = 6;
  bool use_labels = false, prior_water_invalid = false, prior_relax_boundaries = false;

  // The SgmOptions fields a job sets from its rectification, its crop and the memory budget.
  static bool SetByEachJob(const char* key);

  // The matcher of a tile: `sgm` with P2's adaptation in the grey levels of a left crop whose median
  // horizontal step is `left_step` (at least one grey level), and the uniqueness of a run of `pairs`
  // pairs. The disparity range and the memory budget stay the caller's to set.
  SgmOptions ForTile(double left_step, int pairs) const;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    SgmOptions::Fields(o.sgm, [&](const Field& f, auto& member) {
      if (!SetByEachJob(f.key)) visit(f, member);
    });
    visit(Field{"p2_gamma", "steps", 0, 1000,
                "intensity-adaptive P2, P2 / (1 + |dI| / gamma), with gamma in multiples of the left tile's median "
                "horizontal intensity step (independent of bit depth and gain); 0: constant P2"},
          o.p2_gamma);
    visit(Field{"uniqueness_percent_many_pairs", "%", 0, 100,
                "the uniqueness of a run of many_pairs pairs or more: their median votes out what a looser check "
                "lets through, and their points fill what a stricter one rejects"},
          o.uniqueness_percent_many_pairs);
    visit(Field{"many_pairs", "pairs", 1, kUnbounded, "see uniqueness_percent_many_pairs"}, o.many_pairs);
    visit(Field{"use_labels", "", 0, 0,
                "the labels as a matching prior (sgm.h SemanticPrior: each pixel's census counts only neighbours "
                "of its own label); the labels ride along with the points either way",
                "--label-prior"},
          o.use_labels);
    visit(Field{"prior_water_invalid", "", 0, 0, "with the prior: water left unmatched"}, o.prior_water_invalid);
    visit(Field{"prior_relax_boundaries", "", 0, 0, "with the prior: P1 + 1 for jumps across label boundaries"},
          o.prior_relax_boundaries);
  }
};

struct PipelineConfig {
  std::vector<std::string> images, labels;
  std::optional<std::array<double, 4>> aoi_lonlat, aoi_map;
  std::optional<std::array<double, 4>> roi_px;  // x y w h in the first image's pixels
  int epsg = 0;                                 // geo/projected_crs.h; 0: the UTM zone of the AOI's centre
  double resolution_m = 0;
  std::optional<std::array<double, 2>> height_range;
  std::string dem, geoid;
  double height_margin_m = 20;
  std::vector<std::array<int, 2>> pairs;
  PairSelectionOptions selection;
  int tile_size_px = 0, tile_overlap_px = 32;
  int memory_budget_mb = 4096, threads = 0;
  bool pointing_correction = true;
  MatchingConfig matching;
  TriangulationOptions triangulation;
  LabelConsistencyOptions label_consistency = LabelConsistencyOptions::Buildings();
  FusionOptions fusion = FusionOptions::Semantic();
  FlatRegionOptions flat_regions = FlatRegionOptions::Water();
  bool write_cloud = true;
  std::string vertical_datum = "ellipsoid";  // mvs/vertical_datum.h
  bool diagnostics = false;

  bool Check(std::string* why) const;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"images", "", 0, 0, "IMAGE or IMAGE:RPCFILE, at least two"}, o.images);
    visit(Field{"labels", "", 0, 0, "one UInt8 label image per image (US3D codes), or none"}, o.labels);
    visit(Field{"aoi_lonlat", "deg", -180, 180,
                "the AOI as [lon_min, lat_min, lon_max, lat_max]; null (and no aoi_map): the ground two images or "
                "more see",
                "aoi"},
          o.aoi_lonlat);
    visit(Field{"aoi_map", "m", -kUnbounded, kUnbounded,
                "the AOI as [e_min, n_min, e_max, n_max] in epsg's CRS. Read as aoi_utm too, its old name"},
          o.aoi_map);
    visit(Field{"roi_px", "px", 0, kUnbounded,
                "the AOI as [x, y, w, h] in the first image's pixels (s2p's roi): the box of the ground it sees "
                "between the scene's heights",
                "roi"},
          o.roi_px);
    visit(Field{"epsg", "", 0, kUnbounded,
                "output CRS: any projected EPSG CRS in metres with east and north axes (UTM 326zz / 327zz, "
                "Lambert-93 2154, a state plane in metres); 0: the UTM zone of the AOI's centre. Read as utm_epsg "
                "too, its old name"},
          o.epsg);
    visit(Field{"resolution_m", "m", 0, 1000, "grid cell; 0: the first image's GSD at the AOI centre, to 0.1 m",
                "resolution"},
          o.resolution_m);
    // Within 12 km of the ellipsoid: the Earth's surface lies between about -500 m and 8,900 m.
    visit(Field{"height_range", "m", -12000, 12000,
                "ellipsoidal [hmin, hmax]; null: from dem, else per tile from SIFT matches"},
          o.height_range);
    visit(Field{"dem", "", 0, 0, "DEM for the height range of each tile (e.g. SRTM)"}, o.dem);
    visit(Field{"geoid", "", 0, 0, "the geoid grid the DEM's heights are above (e.g. EGM96)"}, o.geoid);
    visit(Field{"height_margin_m", "m", 0, kUnbounded, "added to DEM or SIFT heights"}, o.height_margin_m);
    visit(Field{"pairs", "", 0, kUnbounded, "[[i, j], ...] image indices instead of pair selection"}, o.pairs);
    visit(Field{"selection", "", 0, 0, "pair selection (pair_selection.h)"}, o.selection);
    visit(Field{"tile_size_px", "px", 0, 8192,
                "tile side in pixels of the images' GSD, at least 64; 0: from the memory budget, at most 768"},
          o.tile_size_px);
    visit(Field{"tile_overlap_px", "px", 0, 512, "each tile is matched with this margin; points are kept in its core"},
          o.tile_overlap_px);
    visit(Field{"memory_budget_mb", "MiB", 64, kUnbounded,
                "the jobs in flight: the plan's estimate of each (crops, SIFT's block, the least strip) must fit, "
                "and the matcher's volumes are held to it"},
          o.memory_budget_mb);
    visit(Field{"threads", "", 0, kUnbounded, "threads of the kernels (OpenMP) and of OpenCV (SIFT, WLS); 0: all"},
          o.threads);
    visit(Field{"pointing_correction", "", 0, 0, "SIFT relative pointing correction per tile"}, o.pointing_correction);
    visit(Field{"matching", "", 0, 0, "the matcher (sgm.h), as the pipeline runs it"}, o.matching);
    visit(Field{"triangulation", "", 0, 0, "triangulation.h"}, o.triangulation);
    visit(Field{"label_consistency", "", 0, 0,
                "with label images: each pair's points of the labels listed, checked against the other views' "
                "labels before fusion (label_consistency.h)"},
          o.label_consistency);
    visit(Field{"fusion", "", 0, 0, "fusion.h"}, o.fusion);
    visit(Field{"flat_regions", "", 0, 0, "with label images: regions levelled after fusion (flat_regions.h)"},
          o.flat_regions);
    visit(Field{"write_cloud", "", 0, 0, "write cloud.ply and cloud.las"}, o.write_cloud);
    visit(Field{"vertical_datum", "", 0, 0,
                "the heights written: ellipsoid (WGS 84), egm96 (orthometric above PROJ's egm96_15.gtx; CRS "
                "EPSG:<epsg>+5773) or the path of a geoid grid PROJ reads"},
          o.vertical_datum);
    visit(Field{"diagnostics", "", 0, 0,
                "each job also writes fate.tif (what became of each pixel of its rectified left crop, "
                "core/pixel_fate.h), disparity.tif and rectification.json: what `satstereo eval losses` reads"},
          o.diagnostics);
  }
};

// The table of every key (dotted for sections) with its default, unit, range and meaning, in Markdown:
// the README's, which a test keeps in step.
std::string PipelineConfigKeysMarkdown();

}  // namespace satstereo
