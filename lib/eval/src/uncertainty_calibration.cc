#include "satstereo/eval/uncertainty_calibration.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>

#include "satstereo/core/error.h"
#include "satstereo/core/order_statistics.h"
#include "satstereo/geo/crs.h"
#include "satstereo/io/raster_dataset.h"

namespace satstereo {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

template <typename T>
Image<T> ReadBand(const std::string& path, int band, int width, int height) {
  const RasterDataset file(path);
  if (file.width() != width || file.height() != height) {
    throw Error(ErrorCategory::kInvalidInput, path + ": not the size of the run's dsm.tif");
  }
  return file.Read<T>(band, {0, 0, width, height});
}

}  // namespace

RunCells::RunCells(const std::string& run_dir) {
  const std::filesystem::path dir(run_dir);
  const RasterDataset dsm((dir / "dsm.tif").string());
  const auto g = dsm.geotransform();
  if (!g) throw Error(ErrorCategory::kInvalidInput, dsm.path() + ": no geotransform");
  geotransform_ = *g;
  const int w = dsm.width(), h = dsm.height();
  dsm_ = dsm.Read<float>(1, {0, 0, w, h});
  spread_ = ReadBand<float>((dir / "spread.tif").string(), 1, w, h);
  bound68_ = ReadBand<float>((dir / "uncertainty.tif").string(), 1, w, h);
  bound90_ = ReadBand<float>((dir / "uncertainty.tif").string(), 2, w, h);
  points_ = ReadBand<std::uint16_t>((dir / "count.tif").string(), 1, w, h);
  pairs_ = ReadBand<std::uint16_t>((dir / "count.tif").string(), 2, w, h);
  labels_ = std::filesystem::exists(dir / "labels.tif") ? ReadBand<std::uint8_t>((dir / "labels.tif").string(), 1, w, h)
                                                        : Image<std::uint8_t>(w, h, kNoLabel);
  // filled.tif: 1 filled, 0 measured, 255 no height; without it nothing was filled.
  filled_ = std::filesystem::exists(dir / "filled.tif") ? ReadBand<std::uint8_t>((dir / "filled.tif").string(), 1, w, h)
                                                        : Image<std::uint8_t>(w, h, 0);
}

float RunCells::At(double easting_m, double northing_m, UncertaintySample* sample) const {
  const double c = std::floor((easting_m - geotransform_[0]) / geotransform_[1]);
  const double r = std::floor((northing_m - geotransform_[3]) / geotransform_[5]);
  if (!(c >= 0 && r >= 0 && c < dsm_.width() && r < dsm_.height())) return kNaN;
  const int x = static_cast<int>(c), y = static_cast<int>(r);
  const float height = dsm_(x, y);
  if (std::isnan(height)) return kNaN;
  const FusedCell cell{points_(x, y), pairs_(x, y),       spread_(x, y),
                       labels_(x, y), filled_(x, y) == 1, CellRelief(dsm_.view(), x, y)};
  sample->features = CellUncertaintyFeatures(cell, resolution_m());
  sample->bound68_m = bound68_(x, y);
  sample->bound90_m = bound90_(x, y);
  return height;
}

std::vector<UncertaintySample> SamplesAgainstTruthDsm(const std::string& run_dir, const std::string& truth,
                                                      const DsmEvalOptions& options, DsmRegistration* registration) {
  const std::string dsm = (std::filesystem::path(run_dir) / "dsm.tif").string();
  Image<float> abs_error;
  std::array<double, 6> g{};
  std::string truth_crs;
  const DsmMetrics m = EvaluateDsmFiles(dsm, truth, options, "", "", &abs_error, &g, &truth_crs);
  const std::string run_crs = RasterDataset(dsm).crs_wkt();
  std::optional<CrsTransform> to_run;
  if (truth_crs != run_crs) to_run.emplace(truth_crs, run_crs);
  if (registration) *registration = m.registration;
  const RunCells cells(run_dir);
  std::vector<UncertaintySample> samples;
  for (int y = 0; y < abs_error.height(); ++y) {
    for (int x = 0; x < abs_error.width(); ++x) {
      const float e = abs_error(x, y);
      if (std::isnan(e)) continue;
      // Where the registered DSM's cell at the truth cell's centre came from (the shift in cells).
      const double cx = x + 0.5 - m.registration.dx_px, cy = y + 0.5 - m.registration.dy_px;
      double east = g[0] + cx * g[1] + cy * g[2];
      double north = g[3] + cx * g[4] + cy * g[5];
      double up = 0;
      if (to_run) to_run->Forward(&east, &north, &up);
      UncertaintySample s;
      if (std::isnan(cells.At(east, north, &s))) continue;
      s.abs_error_m = e;
      samples.push_back(s);
    }
  }
  return samples;
}

void ApplyModel(const HeightUncertaintyModel& model, std::vector<UncertaintySample>* samples) {
  for (UncertaintySample& s : *samples) {
    s.bound68_m = HeightUncertaintyModel::Bound(model.bound68, s.features);
    s.bound90_m = std::max(s.bound68_m, HeightUncertaintyModel::Bound(model.bound90, s.features));
  }
}

UncertaintyCalibration CalibrateUncertainty(std::vector<UncertaintySample> samples) {
  UncertaintyCalibration c;
  c.cells = static_cast<std::int64_t>(samples.size());
  if (samples.empty()) return c;
  std::int64_t in68 = 0, in90 = 0;
  std::vector<float> errors;
  for (const UncertaintySample& s : samples) {
    in68 += s.abs_error_m <= s.bound68_m;
    in90 += s.abs_error_m <= s.bound90_m;
    errors.push_back(s.abs_error_m);
  }
  c.within68 = static_cast<double>(in68) / c.cells;
  c.within90 = static_cast<double>(in90) / c.cells;
  c.median_abs_error_m = MedianInPlace(&errors);
  c.deciles.resize(10);
  std::vector<float> predicted, observed;
  for (const bool ninety : {false, true}) {
    // Sorted by the bound (ties by the error, for a total order), cut into ten equal parts.
    std::sort(samples.begin(), samples.end(), [ninety](const UncertaintySample& a, const UncertaintySample& b) {
      const float pa = ninety ? a.bound90_m : a.bound68_m, pb = ninety ? b.bound90_m : b.bound68_m;
      return pa != pb ? pa < pb : a.abs_error_m < b.abs_error_m;
    });
    for (std::size_t d = 0; d < 10; ++d) {
      const std::size_t begin = samples.size() * d / 10, end = samples.size() * (d + 1) / 10;
      if (begin == end) continue;
      predicted.clear();
      observed.clear();
      for (std::size_t i = begin; i < end; ++i) {
        predicted.push_back(ninety ? samples[i].bound90_m : samples[i].bound68_m);
        observed.push_back(samples[i].abs_error_m);
      }
      ReliabilityBin& bin = c.deciles[d];
      (ninety ? bin.predicted90_m : bin.predicted68_m) = MedianInPlace(&predicted);
      (ninety ? bin.observed90_m : bin.observed68_m) = QuantileInPlace(&observed, ninety ? 0.9 : 0.68);
    }
  }
  return c;
}

}  // namespace satstereo
