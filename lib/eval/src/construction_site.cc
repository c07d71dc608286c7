#include "satstereo/eval/construction_site.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "satstereo/core/error.h"
#include "satstereo/core/order_statistics.h"
#include "satstereo/io/json_file.h"

namespace satstereo {

bool InsideConstructionSite(const ConstructionSite& site, double x, double y) {
  // The even-odd rule.
  const std::vector<std::array<double, 2>>& polygon = site.footprint;
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const auto& a = polygon[i];
    const auto& b = polygon[j];
    if ((a[1] > y) != (b[1] > y) && x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0]) inside = !inside;
  }
  return inside;
}

ConstructionSite ReadConstructionSite(const std::string& manifest) {
  const nlohmann::json m = ReadJsonFile(manifest);
  if (!m.contains("construction_site")) {
    throw Error(ErrorCategory::kInvalidInput,
                manifest + ": no construction_site (a manifest from before satstereo synth wrote it: make it again)");
  }
  ConstructionSite site;
  try {
    const nlohmann::json& s = m.at("construction_site");
    site.footprint = s.at("footprint").get<std::vector<std::array<double, 2>>>();
    site.built_from = s.at("built_from").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCategory::kInvalidInput, manifest + ": construction_site: " + e.what());
  }
  if (site.footprint.size() < 3) {
    throw Error(ErrorCategory::kInvalidInput, manifest + ": construction_site: a footprint of fewer than 3 corners");
  }
  return site;
}

RegionScore ScoreConstructionSite(const std::string& dsm, const std::string& truth, const DsmEvalOptions& options,
                                  const ConstructionSite& site) {
  const DsmOnTruthGrid g = ReadDsmOnTruthGrid(dsm, truth, options);
  Image<float> abs_error;
  EvaluateDsmOnGrid(g.dsm.view(), g.truth.view(), g.cell_m, options, {}, {}, &abs_error);
  const std::array<double, 6>& t = g.geotransform;
  RegionScore score;
  std::vector<float> errors;
  double sum2 = 0;
  std::int64_t close = 0;
  for (int y = 0; y < g.truth.height(); ++y) {
    for (int x = 0; x < g.truth.width(); ++x) {
      if (!std::isfinite(g.truth(x, y))) continue;
      const double e = t[0] + (x + 0.5) * t[1] + (y + 0.5) * t[2];
      const double n = t[3] + (x + 0.5) * t[4] + (y + 0.5) * t[5];
      if (!InsideConstructionSite(site, e, n)) continue;
      ++score.truth_cells;
      const float error = abs_error(x, y);
      if (std::isnan(error)) continue;
      ++score.cells;
      errors.push_back(error);
      sum2 += static_cast<double>(error) * error;
      close += error < options.threshold_m;
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  score.median_abs_dz_m = errors.empty() ? nan : MedianInPlace(&errors);
  score.rmse_m = score.cells > 0 ? std::sqrt(sum2 / score.cells) : nan;
  score.completeness = static_cast<double>(close) / std::max<std::int64_t>(1, score.truth_cells);
  return score;
}

}  // namespace satstereo
