#pragma once

#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "satstereo/core/progress.h"
#include "satstereo/io/image_metadata.h"
#include "satstereo/rpc/rpc_model.h"
#include "satstereo/synth/render.h"
#include "satstereo/synth/scene.h"

namespace satstereo {

// A synthetic multi-date dataset: presets "tiny" (unit tests: a 100 m AOI, 3 views), "small" (the
// demo: a 700 m AOI, about 0.5 km2 at 0.5 m, 8 views over 2 years), "us3d" (2048 x 2048 px tiles
// at 0.3 m, 12 views over 2 years) and "city" (the city-scale runs: a 2 km AOI, 4 km2 at 0.5 m, 12
// views over 2 years).
struct SynthOptions {
  std::string preset = "small";
  int views = 0;  // 0: the preset's count
  std::uint64_t seed = 1;
  double pointing_error_px = 0;  // per-view RPC bias of this magnitude, random direction
  // Filled from the preset by Resolve() unless set (> 0).
  double aoi_m = 0, gsd_m = 0, max_building_m = 0;
  int years = 0;
  RenderOptions render;
  // Write into a folder that holds files already (an earlier city's are replaced); without it the
  // folder must be new or empty.
  bool overwrite = false;
  bool Check(std::string* why) const;
  // The preset's values for every field left at 0; throws Error(kInvalidInput) for an unknown preset.
  SynthOptions Resolved() const;

  // The renderer's settings are left out: they are the tests' to set.
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"preset", "", 0, 0,
                "tiny (seconds, for tests), small (the demo), us3d (2048 px tiles), city (2 km, 12 views: city-scale "
                "runs)"},
          o.preset);
    visit(Field{"views", "", 0, 64, "number of views, at least 2; 0: the preset's"}, o.views);
    visit(Field{"seed", "", 0, kUnbounded, "random seed: the same seed gives the same bytes"}, o.seed);
    visit(Field{"pointing_error_px", "px", 0, 50,
                "bias of each view's RPC in a random direction (exercises pointing correction)", "pointing-error"},
          o.pointing_error_px);
    visit(Field{"aoi_m", "m", 0, kUnbounded, "side of the scene's AOI; 0: the preset's"}, o.aoi_m);
    visit(Field{"gsd_m", "m", 0, kUnbounded, "the views' ground sample distance; 0: the preset's"}, o.gsd_m);
    visit(Field{"max_building_m", "m", 0, kUnbounded, "the tallest building; 0: the preset's"}, o.max_building_m);
    visit(Field{"years", "", 0, kUnbounded, "the views' dates span this many years; 0: the preset's"}, o.years);
    visit(Field{"overwrite", "", 0, 0, "write into a folder that holds files (an earlier city's)"}, o.overwrite);
  }
};

struct SynthView {
  std::string name;  // "view_00"
  AcquisitionTime time;
  double incidence_deg = 0, satellite_azimuth_deg = 0;
  SunAngles sun;
  int width = 0, height = 0;
  double rpc_rms_px = 0, rpc_max_px = 0;  // the RPC as stored in the NITF against the physical camera
  double bias_col_px = 0, bias_row_px = 0;
  bool construction_done = true;
  std::string image, labels, points, visible, sunlit;  // file names relative to the output folder
  std::int64_t missed_pixels = 0;
  std::int64_t visible_cells = 0;  // ground-truth cells the view sees (VisibleCells)
  std::int64_t sunlit_cells = 0;   // ground-truth cells the sun reaches at the view's date (SunlitCells)
  double angle_to_north_deg = 0;   // of the image's columns (USE00A's)
  double gsd_m = 0;

  // manifest.json's view (its time as ISO 8601, the sun as two angles).
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"name", "", 0, 0, "view_NN"}, o.name);
    visit(Field{"image", "", 0, 0, "the NITF, relative to the folder"}, o.image);
    visit(Field{"labels", "", 0, 0, "the label each pixel sees"}, o.labels);
    visit(Field{"points", "", 0, 0, "the point each pixel's centre sees"}, o.points);
    visit(Field{"visible", "", 0, 0, "the cells of the truth the view sees"}, o.visible);
    visit(Field{"visible_cells", "", 0, 0, "how many"}, o.visible_cells);
    visit(Field{"sunlit", "", 0, 0, "the cells the sun reaches at the view's date"}, o.sunlit);
    visit(Field{"sunlit_cells", "", 0, 0, "how many"}, o.sunlit_cells);
    visit(Field{"datetime", "", 0, 0, "UTC, ISO 8601"}, o.time);
    auto size = std::tie(o.width, o.height);
    visit(Field{"size", "px", 0, 0, "[width, height]"}, size);
    visit(Field{"incidence_deg", "deg", 0, 0, "off nadir"}, o.incidence_deg);
    visit(Field{"satellite_azimuth_deg", "deg", 0, 0, "clockwise from north"}, o.satellite_azimuth_deg);
    visit(Field{"sun_azimuth_deg", "deg", 0, 0, "clockwise from north"}, o.sun.azimuth_deg);
    visit(Field{"sun_elevation_deg", "deg", 0, 0, "above the horizon"}, o.sun.elevation_deg);
    visit(Field{"angle_to_north_deg", "deg", 0, 0, "of the image's columns"}, o.angle_to_north_deg);
    visit(Field{"gsd_m", "m", 0, 0, "ground sample distance"}, o.gsd_m);
    visit(Field{"rpc_fit_rms_px", "px", 0, 0, "the stored RPC against the physical camera"}, o.rpc_rms_px);
    visit(Field{"rpc_fit_max_px", "px", 0, 0, "its worst"}, o.rpc_max_px);
    auto bias = std::tie(o.bias_col_px, o.bias_row_px);
    visit(Field{"pointing_bias_px", "px", 0, 0, "[column, row] error of the RPC's pointing"}, bias);
    visit(Field{"construction_done", "", 0, 0, "the construction site is built"}, o.construction_done);
    visit(Field{"pixels_without_ground_truth", "px", 0, 0, "pixels that see no cell"}, o.missed_pixels);
  }
};

struct SynthSummary {
  std::vector<SynthView> views;
  int grid_width = 0, grid_height = 0;
  double seconds = 0;
  std::string manifest;  // path of manifest.json

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"manifest", "", 0, 0, "path of manifest.json"}, o.manifest);
    visit(Field{"seconds", "s", 0, 0, "the generation's time"}, o.seconds);
    auto grid = std::tie(o.grid_width, o.grid_height);
    visit(Field{"grid", "cells", 0, 0, "the truth's [width, height]"}, grid);
    visit(Field{"views", "", 0, 0, "as manifest.json lists them"}, o.views);
  }
};

// Generates the scene and its views into `out_dir` (created if missing): gt/{dsm,dtm,ndsm,labels}.tif
// (COG, UTM), per view <name>.ntf (UInt16 11-bit NITF with RPC00B, IDATIM, USE00A),
// <name>_labels.tif (the label each pixel sees) and <name>_points.tif (3 x Float64: UTM easting,
// northing and ellipsoidal height of the point each pixel's centre sees), <name>_visible.tif (UInt8
// on the ground truth's grid: 1 where the view sees the cell, VisibleCells), <name>_sunlit.tif (UInt8
// on that grid: 1 where the sun reaches the cell in that view, SunlitCells), and manifest.json last.
// Deterministic for the options, independent of the thread count.
SynthSummary GenerateDataset(const SynthOptions& options, const std::string& out_dir, const Progress& progress = {});

// The same views of a scene the caller built (MakeFlatScene, AddBuilding, ...): the options' AOI,
// GSD, views, seed and pointing error apply; the scene must hold the AOI plus the parallax of its
// relief at 40 degrees of incidence (Error(kInvalidInput) otherwise).
SynthSummary GenerateDataset(const Scene& scene, const SynthOptions& options, const std::string& out_dir,
                             const Progress& progress = {});

// The city GenerateDataset(options, ...) renders.
Scene GenerateSceneFor(const SynthOptions& options);

}  // namespace satstereo
