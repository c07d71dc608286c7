#include "satstereo/eval/dsm_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "satstereo/core/error.h"
#include "satstereo/core/order_statistics.h"
#include "satstereo/geo/crs.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/raster_warp.h"
#include "semantic_tally.h"

namespace satstereo {

bool DsmEvalOptions::Check(std::string* why) const { return internal::CheckEvalOptions(*this, why); }

namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

double PercentileOf(std::vector<double>* v, double fraction) {
  if (v->empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto k = std::min(v->size() - 1, static_cast<std::size_t>(fraction * static_cast<double>(v->size())));
  std::nth_element(v->begin(), v->begin() + static_cast<std::ptrdiff_t>(k), v->end());
  return (*v)[k];
}

// Per cell of `grid` (row-major), whether its centre lies outside the raster's extent (any CRS).
std::vector<bool> CellsOutsideRaster(const std::string& raster, const TargetGrid& grid) {
  const RasterDataset file(raster);
  const auto dg = file.geotransform();
  if (!dg || file.crs_wkt().empty()) {
    throw Error(ErrorCategory::kInvalidInput, raster + ": cropping to the DSM needs its geotransform and CRS");
  }
  const CrsTransform to_raster(grid.crs, file.crs_wkt());
  const auto& g = *dg;
  const auto& gt = grid.geotransform;
  const double det = g[1] * g[5] - g[2] * g[4];
  std::vector<bool> outside(static_cast<std::size_t>(grid.width) * grid.height, false);
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      double px = gt[0] + (x + 0.5) * gt[1] + (y + 0.5) * gt[2];
      double py = gt[3] + (x + 0.5) * gt[4] + (y + 0.5) * gt[5];
      double pz = 0;
      to_raster.Forward(&px, &py, &pz);
      const double dx = px - g[0], dy = py - g[3];
      const double c = (g[5] * dx - g[2] * dy) / det, r = (-g[4] * dx + g[1] * dy) / det;
      if (!(c >= 0 && r >= 0 && c < file.width() && r < file.height())) {
        outside[static_cast<std::size_t>(y) * grid.width + x] = true;
      }
    }
  }
  return outside;
}

}  // namespace

namespace {

void CheckDsmInputs(ImageView<const float> dsm, ImageView<const float> truth, const DsmEvalOptions& options,
                    ImageView<const std::uint8_t> labels, ImageView<const std::uint8_t> truth_labels,
                    const DsmVisibility* visibility) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "DSM evaluation: " + why);
  if (dsm.width != truth.width || dsm.height != truth.height) {
    throw Error(ErrorCategory::kInvalidInput, "DSM evaluation: the DSM is not on the truth's grid");
  }
  if (labels.empty() != truth_labels.empty()) {
    throw Error(ErrorCategory::kInvalidInput, "DSM evaluation: give both label maps or neither");
  }
  if (visibility != nullptr) {
    const auto on_grid = [&](ImageView<const std::uint8_t> mask) {
      return mask.width == truth.width && mask.height == truth.height;
    };
    const ImageView<const std::uint8_t> lit = visibility->sunlit_by_pair;  // optional
    if (!on_grid(visibility->seen_by_pair) || !on_grid(visibility->seen_by_two) || (!lit.empty() && !on_grid(lit))) {
      throw Error(ErrorCategory::kInvalidInput, "DSM evaluation: a visibility map is not on the truth's grid");
    }
  }
}

// demcompare-style outlier bounds: mean -+ k sigma of dz (none without outlier_sigma).
std::array<double, 2> OutlierBounds(ImageView<const float> d, ImageView<const float> truth,
                                    const DsmEvalOptions& options) {
  std::array<double, 2> keep{-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  if (!(options.outlier_sigma > 0)) return keep;
  double s1 = 0, s2 = 0;
  std::int64_t count = 0;
  for (int y = 0; y < truth.height; ++y)
    for (int x = 0; x < truth.width; ++x)
      if (std::isfinite(truth(x, y)) && std::isfinite(d(x, y))) {
        const double e = static_cast<double>(d(x, y)) - truth(x, y);
        s1 += e;
        s2 += e * e;
        ++count;
      }
  if (count > 1) {
    const double mean = s1 / count, sigma = std::sqrt(std::max(0.0, s2 / count - mean * mean));
    keep = {mean - options.outlier_sigma * sigma, mean + options.outlier_sigma * sigma};
  }
  return keep;
}

// What the pass over the cells gathers besides DsmMetrics' counts.
struct CellErrors {
  std::vector<double> dz, abs_dz;
  double sum = 0, sum2 = 0;
  std::int64_t complete = 0;
  std::map<std::uint8_t, std::vector<double>> class_dz;
  std::map<std::uint8_t, std::int64_t> class_complete, class_truth_cells;
  // Per class (kNoClass: all): by pair, by pair and close, by two, by two and close, sunlit by a
  // pair, sunlit and close.
  std::map<int, std::array<std::int64_t, 6>> seen;
};
constexpr int kNoClass = 256;

// The errors' statistics (mean, RMSE, NMAD, median, Z68, Z90, completeness, correctness).
void ErrorStatistics(const CellErrors& c, DsmMetrics* m) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double n = static_cast<double>(m->both_cells);
  m->mean_dz_m = m->both_cells ? c.sum / n : nan;
  m->rmse_m = m->both_cells ? std::sqrt(c.sum2 / n) : nan;
  std::vector<double> copy = c.dz;
  const double median = UpperMedianInPlace(&copy);
  std::vector<double> deviation;
  for (double e : c.dz) deviation.push_back(std::abs(e - median));
  m->nmad_m = 1.4826 * UpperMedianInPlace(&deviation);
  std::vector<double> a = c.abs_dz;
  m->median_abs_dz_m = UpperMedianInPlace(&a);
  m->z68_m = PercentileOf(&a, 0.68);
  m->z90_m = PercentileOf(&a, 0.90);
  m->completeness = m->truth_cells ? static_cast<double>(c.complete) / static_cast<double>(m->truth_cells) : 0.0;
  m->correctness = m->both_cells ? static_cast<double>(c.complete) / n : 0.0;
}

void ClassStatistics(CellErrors& c, DsmMetrics* m) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (auto& [label, values] : c.class_dz) {
    DsmClassScore s;
    s.cells = static_cast<std::int64_t>(values.size());
    double q = 0;
    for (double e : values) q += e * e;
    s.rmse_m = values.empty() ? nan : std::sqrt(q / static_cast<double>(values.size()));
    std::vector<double> a;
    for (double e : values) a.push_back(std::abs(e));
    s.median_abs_dz_m = UpperMedianInPlace(&a);
    const std::int64_t truth_cells = c.class_truth_cells[label];
    s.truth_cells = truth_cells;
    s.completeness =
        truth_cells ? static_cast<double>(c.class_complete[label]) / static_cast<double>(truth_cells) : 0.0;
    m->per_class[label] = s;
  }
}

void VisibleShares(CellErrors& c, bool sunlit, DsmMetrics* m) {
  const auto shares = [&](int label, std::int64_t truth_cells, std::optional<VisibleShare>* by_pair,
                          std::optional<VisibleShare>* by_two, std::optional<VisibleShare>* lit) {
    const std::array<std::int64_t, 6> n = c.seen[label];
    const auto ratio = [](std::int64_t a, std::int64_t b) { return b ? static_cast<double>(a) / b : 0.0; };
    *by_pair = VisibleShare{n[0], ratio(n[0], truth_cells), ratio(n[1], n[0])};
    *by_two = VisibleShare{n[2], ratio(n[2], truth_cells), ratio(n[3], n[2])};
    if (sunlit) *lit = VisibleShare{n[4], ratio(n[4], truth_cells), ratio(n[5], n[4])};
  };
  shares(kNoClass, m->truth_cells, &m->seen_by_pair, &m->seen_by_two, &m->sunlit_by_pair);
  for (auto& [label, s] : m->per_class) {
    shares(label, c.class_truth_cells[label], &s.seen_by_pair, &s.seen_by_two, &s.sunlit_by_pair);
  }
}

}  // namespace

DsmMetrics EvaluateDsmOnGrid(ImageView<const float> dsm, ImageView<const float> truth, std::array<double, 2> cell_m,
                             const DsmEvalOptions& options, ImageView<const std::uint8_t> labels,
                             ImageView<const std::uint8_t> truth_labels, Image<float>* abs_error,
                             const DsmVisibility* visibility) {
  CheckDsmInputs(dsm, truth, options, labels, truth_labels, visibility);
  DsmMetrics m;
  m.has_labels = !labels.empty();
  const bool sunlit = visibility != nullptr && !visibility->sunlit_by_pair.empty();
  Image<float> moved;
  if (options.register_dsm) {
    m.registration = RegisterDsm(dsm, truth, cell_m, options.max_shift_m);
    if (m.registration.applied) moved = ApplyRegistration(dsm, m.registration);
  }
  const ImageView<const float> d = moved.empty() ? dsm : moved.view();
  const auto [keep_lo, keep_hi] = OutlierBounds(d, truth, options);
  CellErrors c;
  internal::SemanticTally tally(options.classes, options.strict);
  if (abs_error != nullptr) *abs_error = Image<float>(truth.width, truth.height, kNan);
  for (int y = 0; y < truth.height; ++y) {
    for (int x = 0; x < truth.width; ++x) {
      const float t = truth(x, y), v = d(x, y);
      const bool truth_valid = std::isfinite(t), dsm_valid = std::isfinite(v);
      m.truth_cells += truth_valid;
      m.dsm_cells += dsm_valid;
      const double e = truth_valid && dsm_valid ? static_cast<double>(v) - t : 0.0;
      const bool close = truth_valid && dsm_valid && std::abs(e) < options.threshold_m;
      if (truth_valid && dsm_valid && (e < keep_lo || e > keep_hi)) {
        ++m.outlier_cells;
      } else if (truth_valid && dsm_valid) {
        if (abs_error != nullptr) (*abs_error)(x, y) = static_cast<float>(std::abs(e));
        ++m.both_cells;
        c.dz.push_back(e);
        c.abs_dz.push_back(std::abs(e));
        c.sum += e;
        c.sum2 += e * e;
      }
      c.complete += close;
      if (visibility != nullptr && truth_valid) {
        const bool by_pair = visibility->seen_by_pair(x, y) != 0, by_two = visibility->seen_by_two(x, y) != 0;
        const bool lit = sunlit && visibility->sunlit_by_pair(x, y) != 0;
        for (const int k : {kNoClass, m.has_labels ? static_cast<int>(truth_labels(x, y)) : kNoClass}) {
          std::array<std::int64_t, 6>& n = c.seen[k];
          n[0] += by_pair;
          n[1] += by_pair && close;
          n[2] += by_two;
          n[3] += by_two && close;
          n[4] += lit;
          n[5] += lit && close;
          if (!m.has_labels) break;
        }
      }
      if (!m.has_labels) continue;
      const std::uint8_t truth_label = truth_labels(x, y), label = labels(x, y);
      if (!tally.Scored(truth_label)) continue;
      if (truth_valid) {
        if (dsm_valid) c.class_dz[truth_label].push_back(e);
        c.class_complete[truth_label] += close;
        ++c.class_truth_cells[truth_label];
        c.class_dz[truth_label];  // present even without DSM cells
      }
      tally.Add(truth_label, label, truth_valid, close);
    }
  }
  ErrorStatistics(c, &m);
  ClassStatistics(c, &m);
  if (visibility != nullptr) VisibleShares(c, sunlit, &m);
  if (m.has_labels) {
    std::map<std::uint8_t, ClassScore> plain, combined;
    tally.Finish(&plain, &combined, &m.miou, &m.combined_miou);
    m.iou = internal::IouByClass(plain);
    m.combined_iou = internal::IouByClass(combined);
    m.confusion = tally.confusion();
  } else {
    m.miou = m.combined_miou = std::numeric_limits<double>::quiet_NaN();
  }
  return m;
}

DsmOnTruthGrid ReadDsmOnTruthGrid(const std::string& dsm, const std::string& truth, const DsmEvalOptions& options,
                                  const std::string& labels, const std::string& truth_labels) {
  const RasterDataset truth_file(truth);
  const auto gt = truth_file.geotransform();
  if (!gt || truth_file.crs_wkt().empty()) {
    throw Error(ErrorCategory::kInvalidInput, truth + ": the ground truth needs a geotransform and a CRS");
  }
  Image<float> t = truth_file.ReadAs<float>(1, PixelWindow{0, 0, truth_file.width(), truth_file.height()});
  if (const auto nodata = truth_file.nodata()) {
    for (int y = 0; y < t.height(); ++y)
      for (int x = 0; x < t.width(); ++x)
        if (t(x, y) == static_cast<float>(*nodata)) t(x, y) = kNan;
  }
  TargetGrid grid{truth_file.width(), truth_file.height(), *gt, truth_file.crs_wkt()};
  Image<float> d = WarpOntoGrid(dsm, grid);
  std::vector<bool> outside;
  if (options.crop_to_dsm) {
    outside = CellsOutsideRaster(dsm, grid);
    for (int y = 0; y < grid.height; ++y) {
      for (int x = 0; x < grid.width; ++x) {
        if (outside[static_cast<std::size_t>(y) * grid.width + x]) t(x, y) = kNan;
      }
    }
  }
  // A DSM that misses the truth (elsewhere, or labelled with another CRS) has nothing to score: an
  // error, not metrics of nothing. Its raster's corners, in the truth's CRS, against the truth's.
  {
    const RasterDataset dsm_file(dsm);
    const auto dg = dsm_file.geotransform();
    if (dg && !dsm_file.crs_wkt().empty()) {
      const CrsTransform to_truth(dsm_file.crs_wkt(), grid.crs);
      double e0 = std::numeric_limits<double>::infinity(), e1 = -e0, n0 = e0, n1 = -e0;
      for (const auto& [c, r] : {std::pair<double, double>{0, 0},
                                 {1.0 * dsm_file.width(), 0},
                                 {0, 1.0 * dsm_file.height()},
                                 {1.0 * dsm_file.width(), 1.0 * dsm_file.height()}}) {
        double x = (*dg)[0] + c * (*dg)[1] + r * (*dg)[2], y = (*dg)[3] + c * (*dg)[4] + r * (*dg)[5], z = 0;
        to_truth.Forward(&x, &y, &z);
        e0 = std::min(e0, x), e1 = std::max(e1, x), n0 = std::min(n0, y), n1 = std::max(n1, y);
      }
      const double te0 = std::min((*gt)[0], (*gt)[0] + grid.width * (*gt)[1] + grid.height * (*gt)[2]);
      const double te1 = std::max((*gt)[0], (*gt)[0] + grid.width * (*gt)[1] + grid.height * (*gt)[2]);
      const double tn0 = std::min((*gt)[3], (*gt)[3] + grid.width * (*gt)[4] + grid.height * (*gt)[5]);
      const double tn1 = std::max((*gt)[3], (*gt)[3] + grid.width * (*gt)[4] + grid.height * (*gt)[5]);
      if (!(e0 < te1 && te0 < e1 && n0 < tn1 && tn0 < n1)) {
        throw Error(ErrorCategory::kNoOverlap, dsm + ": its extent does not meet the ground truth " + truth +
                                                   " (another place, or another CRS than its georeferencing says?)");
      }
    }
  }
  std::array<double, 2> cell{std::hypot((*gt)[1], (*gt)[4]), std::hypot((*gt)[2], (*gt)[5])};
  if (IsGeographicCrs(grid.crs)) {
    // Degrees to metres on the ground at the grid's centre latitude (WGS84 radii of curvature).
    const double lat = ((*gt)[3] + (*gt)[5] * grid.height * 0.5) * std::numbers::pi / 180.0;
    const double a = 6378137.0, e2 = 0.00669437999014;
    const double w = std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
    const double per_degree_east = std::numbers::pi / 180.0 * a * std::cos(lat) / w;
    const double per_degree_north = std::numbers::pi / 180.0 * a * (1 - e2) / (w * w * w);
    cell = {cell[0] * per_degree_east, cell[1] * per_degree_north};
  }
  Image<std::uint8_t> l, tl;
  if (!labels.empty() || !truth_labels.empty()) {
    if (labels.empty() || truth_labels.empty()) {
      throw Error(ErrorCategory::kInvalidInput, "DSM evaluation: give both label maps or neither");
    }
    const Image<float> lf = WarpOntoGrid(labels, grid, "near");
    const Image<float> tf = WarpOntoGrid(truth_labels, grid, "near");
    l = Image<std::uint8_t>(grid.width, grid.height, 65);
    tl = Image<std::uint8_t>(grid.width, grid.height, 65);
    for (int y = 0; y < grid.height; ++y) {
      for (int x = 0; x < grid.width; ++x) {
        if (std::isfinite(lf(x, y))) l(x, y) = static_cast<std::uint8_t>(lf(x, y));
        if (std::isfinite(tf(x, y))) tl(x, y) = static_cast<std::uint8_t>(tf(x, y));
        if (!outside.empty() && outside[static_cast<std::size_t>(y) * grid.width + x]) tl(x, y) = 65;
      }
    }
  }
  return {std::move(d), std::move(t), std::move(l), std::move(tl), *gt, grid.crs, cell};
}

DsmMetrics EvaluateDsmFiles(const std::string& dsm, const std::string& truth, const DsmEvalOptions& options,
                            const std::string& labels, const std::string& truth_labels, Image<float>* abs_error,
                            std::array<double, 6>* geotransform, std::string* crs, const DsmVisibility* visibility) {
  const DsmOnTruthGrid g = ReadDsmOnTruthGrid(dsm, truth, options, labels, truth_labels);
  if (geotransform != nullptr) *geotransform = g.geotransform;
  if (crs != nullptr) *crs = g.crs;
  return EvaluateDsmOnGrid(g.dsm.view(), g.truth.view(), g.cell_m, options, g.labels.view(), g.truth_labels.view(),
                           abs_error, visibility);
}

}  // namespace satstereo
