#pragma once

#include <cstdint>
#include <string>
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
};

struct SynthSummary {
  std::vector<SynthView> views;
  int grid_width = 0, grid_height = 0;
  double seconds = 0;
  std::string manifest;  // path of manifest.json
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
