#pragma once

// A synthetic scene's construction site (manifest.json's "construction_site": the finished building's
// footprint and the first day it stands), scored alone: what a DSM makes of a place that changed
// between the dates of its views, against the truth (the finished building).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "satstereo/core/schema.h"
#include "satstereo/eval/dsm_metrics.h"

namespace satstereo {

struct ConstructionSite {
  std::vector<std::array<double, 2>> footprint;  // corners in the scene's CRS
  std::string built_from;                        // YYYY-MM-DD
};

// The site of a manifest; Error(kInvalidInput) naming the file when it has none (a manifest from
// before synth wrote it, or a scene without one).
ConstructionSite ReadConstructionSite(const std::string& manifest);

// Whether a point of the scene's CRS lies inside the site's footprint.
bool InsideConstructionSite(const ConstructionSite& site, double easting_m, double northing_m);

// A DSM's figures on a set of truth cells, after the whole DSM's registration.
struct RegionScore {
  std::int64_t truth_cells = 0, cells = 0;  // the region's truth cells, and those with a DSM height
  double median_abs_dz_m = 0, rmse_m = 0, completeness = 0;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"truth_cells", "", 0, 0, "truth cells in the region"}, o.truth_cells);
    visit(Field{"cells", "", 0, 0, "of them with a DSM height"}, o.cells);
    visit(Field{"median_abs_dz_m", "m", 0, 0, "median |dZ| there (null: none)"}, o.median_abs_dz_m);
    visit(Field{"rmse_m", "m", 0, 0, "RMSE there"}, o.rmse_m);
    visit(Field{"completeness", "", 0, 0, "share of its truth cells within the threshold"}, o.completeness);
  }
};

// The DSM (files, as EvaluateDsmFiles reads them) scored on the truth cells whose centres lie inside
// the site's footprint.
RegionScore ScoreConstructionSite(const std::string& dsm, const std::string& truth, const DsmEvalOptions& options,
                                  const ConstructionSite& site);

}  // namespace satstereo
