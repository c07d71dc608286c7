#include "satstereo/eval/uncertainty_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "satstereo/core/error.h"

namespace satstereo {

namespace {

// At most this many samples of a scene take part (every k-th, in order): the fit's cost, not its
// answer, grows beyond.
constexpr std::size_t kMaxSamplesPerScene = 200000;
constexpr int kIterations = 200;
// |residual| below this weighs as this in the reweighting (the check loss has a kink at 0).
constexpr double kMinResidual = 1e-4;
// A ridge on the slopes (not the intercept), for a feature no scene varies (no water in any of them).
constexpr double kRidge = 1e-6;

struct Row {
  Eigen::Matrix<double, kUncertaintyFeatures, 1> x;
  double y, weight;
};

std::vector<Row> Rows(const std::vector<UncertaintyScene>& scenes) {
  std::vector<Row> rows;
  std::size_t used_scenes = 0;
  for (const UncertaintyScene& scene : scenes) used_scenes += !scene.samples.empty();
  for (const UncertaintyScene& scene : scenes) {
    if (scene.samples.empty()) continue;
    const std::size_t step = (scene.samples.size() + kMaxSamplesPerScene - 1) / kMaxSamplesPerScene;
    const std::size_t n = (scene.samples.size() + step - 1) / step;
    // Each scene weighs the same: a ZY-3 block's 20 000 points as much as a city's 2 million cells.
    const double weight = 1.0 / (static_cast<double>(n) * used_scenes);
    for (std::size_t i = 0; i < scene.samples.size(); i += step) {
      const UncertaintySample& s = scene.samples[i];
      Row r;
      for (int k = 0; k < kUncertaintyFeatures; ++k) r.x[k] = s.features[static_cast<std::size_t>(k)];
      r.y = std::log(static_cast<double>(s.abs_error_m) + kUncertaintyOffsetM);
      r.weight = weight;
      rows.push_back(r);
    }
  }
  return rows;
}

Eigen::Matrix<double, kUncertaintyFeatures, 1> WeightedLeastSquares(const std::vector<Row>& rows,
                                                                    const std::vector<double>& weights) {
  using Matrix = Eigen::Matrix<double, kUncertaintyFeatures, kUncertaintyFeatures>;
  Matrix a = Matrix::Zero();
  Eigen::Matrix<double, kUncertaintyFeatures, 1> b = Eigen::Matrix<double, kUncertaintyFeatures, 1>::Zero();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    a.noalias() += weights[i] * rows[i].x * rows[i].x.transpose();
    b.noalias() += weights[i] * rows[i].y * rows[i].x;
  }
  for (int k = 1; k < kUncertaintyFeatures; ++k) a(k, k) += kRidge;
  return a.ldlt().solve(b);
}

}  // namespace

UncertaintyFeatures FitQuantileRegression(const std::vector<UncertaintyScene>& scenes, double tau) {
  if (!(tau > 0 && tau < 1)) throw Error(ErrorCategory::kInvalidInput, "quantile regression: tau must be in (0, 1)");
  const std::vector<Row> rows = Rows(scenes);
  if (rows.empty()) throw Error(ErrorCategory::kInvalidInput, "uncertainty fit: no samples");
  std::vector<double> weights(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) weights[i] = rows[i].weight;
  Eigen::Matrix<double, kUncertaintyFeatures, 1> beta = WeightedLeastSquares(rows, weights);
  for (int iteration = 0; iteration < kIterations; ++iteration) {
    // The check loss tau * r (r > 0), (tau - 1) * r (r < 0) as a weighted square: r^2 / |r_previous|.
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double r = rows[i].y - rows[i].x.dot(beta);
      weights[i] = rows[i].weight * (r > 0 ? tau : 1 - tau) / std::max(std::abs(r), kMinResidual);
    }
    const Eigen::Matrix<double, kUncertaintyFeatures, 1> next = WeightedLeastSquares(rows, weights);
    const double change = (next - beta).cwiseAbs().maxCoeff();
    beta = next;
    if (change < 1e-9) break;
  }
  UncertaintyFeatures out{};
  for (int k = 0; k < kUncertaintyFeatures; ++k) out[static_cast<std::size_t>(k)] = beta[k];
  return out;
}

HeightUncertaintyModel FitHeightUncertainty(const std::vector<UncertaintyScene>& scenes) {
  HeightUncertaintyModel m;
  m.bound68 = FitQuantileRegression(scenes, 0.68);
  m.bound90 = FitQuantileRegression(scenes, 0.90);
  for (const UncertaintyScene& s : scenes) m.fitted_on.push_back(s.name);
  return m;
}

std::string HeightUncertaintyModelJson(const HeightUncertaintyModel& model,
                                       const std::vector<UncertaintyScene>& scenes) {
  nlohmann::json j;
  j["format"] = "satstereo height uncertainty model 1";
  j["offset_m"] = kUncertaintyOffsetM;
  j["features"] = kUncertaintyFeatureNames;
  // Rounded to 6 decimals: the refit compares to 1e-4, and the file reads well.
  const auto rounded = [](const UncertaintyFeatures& b) {
    nlohmann::json list = nlohmann::json::array();
    for (const double v : b) list.push_back(std::round(v * 1e6) / 1e6);
    return list;
  };
  j["bound68"] = rounded(model.bound68);
  j["bound90"] = rounded(model.bound90);
  nlohmann::json fitted = nlohmann::json::array();
  for (const UncertaintyScene& s : scenes) {
    std::vector<UncertaintySample> samples = s.samples;
    ApplyModel(model, &samples);
    const UncertaintyCalibration c = CalibrateUncertainty(std::move(samples));
    fitted.push_back({{"scene", s.name},
                      {"samples", s.samples.size()},
                      {"within68", std::round(c.within68 * 1e4) / 1e4},
                      {"within90", std::round(c.within90 * 1e4) / 1e4},
                      {"median_abs_error_m", std::round(c.median_abs_error_m * 1e4) / 1e4}});
  }
  j["provenance"] = {
      {"scenes", model.fitted_on}, {"commit", model.commit}, {"command", model.command}, {"in_sample", fitted}};
  return j.dump(2) + "\n";
}

}  // namespace satstereo
