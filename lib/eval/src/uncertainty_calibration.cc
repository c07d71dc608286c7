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
#include "satstereo/mvs/fused_tile_file.h"

namespace satstereo {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// `tile` pasted into `grid` at its place; false when it does not fit.
template <typename T>
bool Paste(const Image<T>& tile, int col0, int row0, Image<T>* grid) {
  if (col0 < 0 || row0 < 0 || col0 + tile.width() > grid->width() || row0 + tile.height() > grid->height()) {
    return false;
  }
  for (int y = 0; y < tile.height(); ++y) {
    for (int x = 0; x < tile.width(); ++x) (*grid)(col0 + x, row0 + y) = tile(x, y);
  }
  return true;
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
  FusedRasters& f = fused_;
  f.dsm = Image<float>(w, h, kNaN);
  f.labels = Image<std::uint8_t>(w, h, kNoLabel);
  f.count = Image<std::uint16_t>(w, h, 0);
  f.pairs = Image<std::uint8_t>(w, h, 0);
  f.mad = Image<float>(w, h, kNaN);
  f.filled = Image<std::uint8_t>(w, h, 0);
  f.bound68 = Image<float>(w, h, kNaN);
  f.bound90 = Image<float>(w, h, kNaN);
  f.base_to_height = Image<float>(w, h, kNaN);
  std::error_code ec;
  int tiles = 0;
  FusedTileFile tile;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "fused", ec)) {
    if (entry.path().extension() != ".tile") continue;
    ReadFusedTileFile(entry.path().string(), &tile);
    const FusedRasters& t = tile.rasters;
    const bool fits = Paste(t.dsm, t.col0, t.row0, &f.dsm) && Paste(t.labels, t.col0, t.row0, &f.labels) &&
                      Paste(t.count, t.col0, t.row0, &f.count) && Paste(t.pairs, t.col0, t.row0, &f.pairs) &&
                      Paste(t.mad, t.col0, t.row0, &f.mad) && Paste(t.filled, t.col0, t.row0, &f.filled) &&
                      Paste(t.bound68, t.col0, t.row0, &f.bound68) && Paste(t.bound90, t.col0, t.row0, &f.bound90) &&
                      Paste(t.base_to_height, t.col0, t.row0, &f.base_to_height);
    if (!fits) throw Error(ErrorCategory::kInvalidInput, entry.path().string() + ": outside the grid of " + dsm.path());
    ++tiles;
  }
  if (tiles == 0) {
    throw Error(ErrorCategory::kIo,
                (dir / "fused").string() + ": no fused tile (the features are fusion's own rasters)");
  }
}

float RunCells::At(double easting_m, double northing_m, UncertaintySample* sample) const {
  const double c = std::floor((easting_m - geotransform_[0]) / geotransform_[1]);
  const double r = std::floor((northing_m - geotransform_[3]) / geotransform_[5]);
  if (!(c >= 0 && r >= 0 && c < dsm_.width() && r < dsm_.height())) return kNaN;
  const int x = static_cast<int>(c), y = static_cast<int>(r);
  const float height = dsm_(x, y);
  if (std::isnan(height) || std::isnan(fused_.dsm(x, y))) return kNaN;
  const FusedRasters& f = fused_;
  const FusedCell cell{f.count(x, y),         f.pairs(x, y),       f.mad(x, y),
                       f.labels(x, y),        f.filled(x, y) != 0, CellRelief(f.dsm.view(), x, y),
                       f.base_to_height(x, y)};
  sample->features = CellUncertaintyFeatures(cell, resolution_m());
  sample->bound68_m = f.bound68(x, y);
  sample->bound90_m = f.bound90(x, y);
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
