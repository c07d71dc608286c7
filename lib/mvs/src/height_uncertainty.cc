#include "satstereo/mvs/height_uncertainty.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "satstereo/core/error.h"

namespace satstereo {

// docs/uncertainty_model.json, as CMake put it into uncertainty_model_data.cc.
extern const char* const kUncertaintyModelJson;

const std::array<const char*, kUncertaintyFeatures> kUncertaintyFeatureNames = {
    "intercept",  "log_spread", "inverse_pairs", "log_points",     "filled",     "neighbours",
    "vegetation", "building",   "water",         "log_resolution", "log_relief", "log_inverse_base_to_height"};

UncertaintyFeatures CellUncertaintyFeatures(const FusedCell& cell, double resolution_m) {
  const double spread = std::isfinite(cell.spread_m) ? cell.spread_m : 0.0;
  UncertaintyFeatures x{};
  x[0] = 1;
  x[1] = std::log(spread + kUncertaintyOffsetM);
  x[2] = 1.0 / std::max(1, cell.pairs);
  x[3] = std::log(std::max(1, cell.points));
  x[4] = cell.filled ? 1 : 0;
  x[5] = !cell.filled && cell.points == 0 ? 1 : 0;
  x[6] = cell.label == 5 ? 1 : 0;  // high vegetation
  x[7] = cell.label == 6 ? 1 : 0;  // building
  x[8] = cell.label == 9 ? 1 : 0;  // water
  x[9] = std::log(resolution_m / 0.5);
  x[10] = std::log((std::isfinite(cell.relief_m) ? cell.relief_m : 0.0) + kUncertaintyOffsetM);
  x[11] = std::isfinite(cell.base_to_height) && cell.base_to_height > 0 ? std::log(0.5 / cell.base_to_height) : 0.0;
  return x;
}

float CellRelief(ImageView<const float> dsm, int x, int y) {
  const float h = dsm(x, y);
  float relief = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = x + dx, yy = y + dy;
      if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= dsm.width || yy >= dsm.height) continue;
      const float n = dsm(xx, yy);
      if (std::isfinite(n)) relief = std::max(relief, std::abs(n - h));
    }
  }
  return relief;
}

float HeightUncertaintyModel::Bound(const UncertaintyFeatures& b, const UncertaintyFeatures& x) {
  double v = 0;
  for (int i = 0; i < kUncertaintyFeatures; ++i) v += b[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(i)];
  return static_cast<float>(std::max(0.0, std::exp(v) - kUncertaintyOffsetM));
}

HeightUncertaintyModel HeightUncertaintyModel::FromJsonText(const std::string& text) {
  HeightUncertaintyModel m;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (j.at("offset_m").get<double>() != kUncertaintyOffsetM) {
      throw Error(ErrorCategory::kInvalidInput, "uncertainty model: offset_m is not this build's");
    }
    const nlohmann::json& names = j.at("features");
    if (names.size() != kUncertaintyFeatures) {
      throw Error(ErrorCategory::kInvalidInput, "uncertainty model: " + std::to_string(names.size()) +
                                                    " features, this build has " +
                                                    std::to_string(kUncertaintyFeatures));
    }
    for (int i = 0; i < kUncertaintyFeatures; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      if (names[k].get<std::string>() != kUncertaintyFeatureNames[k]) {
        throw Error(ErrorCategory::kInvalidInput, "uncertainty model: feature " + std::to_string(i) + " is '" +
                                                      names[k].get<std::string>() + "', this build's '" +
                                                      kUncertaintyFeatureNames[k] + "'");
      }
      m.bound68[k] = j.at("bound68").at(k).get<double>();
      m.bound90[k] = j.at("bound90").at(k).get<double>();
    }
    const nlohmann::json& p = j.at("provenance");
    m.fitted_on = p.at("scenes").get<std::vector<std::string>>();
    m.commit = p.at("commit").get<std::string>();
    m.command = p.at("command").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCategory::kInvalidInput, std::string("uncertainty model: ") + e.what());
  }
  return m;
}

const HeightUncertaintyModel& HeightUncertaintyModel::Fitted() {
  static const HeightUncertaintyModel model = FromJsonText(kUncertaintyModelJson);
  return model;
}

void AddHeightBounds(const HeightUncertaintyModel& model, double resolution_m, FusedRasters* r, CellWindow cells) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const int w = r->dsm.width(), h = r->dsm.height();
  if (r->bound68.width() != w || r->bound68.height() != h) r->bound68 = Image<float>(w, h, kNaN);
  if (r->bound90.width() != w || r->bound90.height() != h) r->bound90 = Image<float>(w, h, kNaN);
  if (cells.width == 0) cells = {0, 0, w, h};
  for (int y = cells.row0; y < cells.row0 + cells.height; ++y) {
    for (int x = cells.col0; x < cells.col0 + cells.width; ++x) {
      if (std::isnan(r->dsm(x, y))) {
        r->bound68(x, y) = kNaN;
        r->bound90(x, y) = kNaN;
        continue;
      }
      const float bh = r->base_to_height.empty() ? kNaN : r->base_to_height(x, y);
      const FusedCell cell{r->count(x, y),
                           r->pairs(x, y),
                           r->mad(x, y),
                           r->labels(x, y),
                           r->filled(x, y) != 0,
                           CellRelief(r->dsm.view(), x, y),
                           bh};
      const UncertaintyFeatures f = CellUncertaintyFeatures(cell, resolution_m);
      r->bound68(x, y) = HeightUncertaintyModel::Bound(model.bound68, f);
      // Two quantiles fitted apart may cross where the data are thin: the 90 % bound is never the lower.
      r->bound90(x, y) = std::max(r->bound68(x, y), HeightUncertaintyModel::Bound(model.bound90, f));
    }
  }
}

}  // namespace satstereo
