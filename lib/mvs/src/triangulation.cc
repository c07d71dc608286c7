#include "satstereo/mvs/triangulation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

#include "rpc_intersection.h"
#include "satstereo/core/check.h"
#include "satstereo/core/error.h"
#include "satstereo/core/loop_failure.h"
#include "satstereo/geo/local_enu_frame.h"
#include "satstereo/geo/local_map_projection.h"
#include "satstereo/rpc/projection_fit.h"

namespace satstereo {

namespace {

using internal::RefineOnRpcs;

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector2d Apply(const Eigen::Matrix3d& H, double x, double y) {
  return (H * Eigen::Vector3d(x, y, 1.0)).hnormalized();
}

// The viewing ray of pixel (x, y) of x ~ P X: the intersection of the planes (p1 - x p3) X = 0 and
// (p2 - y p3) X = 0, as its point nearest to the frame's origin and its unit direction.
struct Ray {
  Eigen::Vector3d point, direction;
};
bool RayOf(const Eigen::Matrix<double, 3, 4>& P, const Eigen::Vector2d& pixel, Ray* ray) {
  Eigen::Matrix<double, 2, 4> A;
  A.row(0) = P.row(0) - pixel.x() * P.row(2);
  A.row(1) = P.row(1) - pixel.y() * P.row(2);
  const Eigen::Matrix<double, 2, 3> N = A.leftCols<3>();
  const Eigen::Vector3d direction = N.row(0).transpose().cross(N.row(1).transpose());
  const double norm = direction.norm();
  if (!(norm > 0) || !std::isfinite(norm)) return false;
  const Eigen::Matrix2d NNt = N * N.transpose();
  ray->point = -N.transpose() * NNt.ldlt().solve(A.col(3));
  ray->direction = direction / norm;
  return ray->point.allFinite();
}

// Midpoint of the shortest segment between two rays, its length and the angle between them.
bool Intersect(const Ray& a, const Ray& b, Eigen::Vector3d* midpoint, double* distance, double* angle_deg) {
  const Eigen::Vector3d w0 = a.point - b.point;
  const double uv = a.direction.dot(b.direction);
  const double denom = 1.0 - uv * uv;  // unit directions
  if (!(denom > 1e-18)) return false;
  const double d = a.direction.dot(w0), e = b.direction.dot(w0);
  const double s = (uv * e - d) / denom;
  const double t = (e - uv * d) / denom;
  const Eigen::Vector3d pa = a.point + s * a.direction;
  const Eigen::Vector3d pb = b.point + t * b.direction;
  *midpoint = 0.5 * (pa + pb);
  *distance = (pa - pb).norm();
  *angle_deg = std::acos(std::min(1.0, std::abs(uv))) / kDeg;
  return midpoint->allFinite();
}

double Median(std::vector<float> values) {
  if (values.empty()) return 0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

void CheckLayer(int width, int height, int disparity_width, int disparity_height, const char* name) {
  if (width == 0 && height == 0) return;
  if (width != disparity_width || height != disparity_height) {
    throw Error(ErrorCategory::kInvalidInput, std::string("triangulation: the ") + name + " layer is " +
                                                  std::to_string(width) + " x " + std::to_string(height) +
                                                  ", the disparity " + std::to_string(disparity_width) + " x " +
                                                  std::to_string(disparity_height));
  }
}

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// How far beyond the tile's heights the projections are fitted: the points a wrong match puts
// outside the range stay well modelled.
double FitHeightMargin(double min_h_m, double max_h_m) { return 0.1 * (max_h_m - min_h_m) + 10.0; }
// The local map projection is used where its check grid is within this of the exact conversions.
constexpr double kLocalMapBoundM = 1e-3;

// The map projection over the frame's part of the job: the left window's corners at the heights the
// projections were fitted over, widened by half on each side. Null when the corners do not localize
// or the fit misses kLocalMapBoundM; the points then take the exact conversions, as do the points
// outside the box.
std::unique_ptr<LocalMapProjection> JobMapProjection(const RpcModel& left, const ImageWindow& window, double min_h_m,
                                                     double max_h_m, const LocalEnuFrame& frame,
                                                     const ProjectedCrs& crs) {
  const double margin = FitHeightMargin(min_h_m, max_h_m);
  EnuPoint low{kInfinity, kInfinity, kInfinity}, high{-kInfinity, -kInfinity, -kInfinity};
  try {
    for (const double h : {min_h_m - margin, max_h_m + margin}) {
      for (const double col : {window.x, window.x + window.width}) {
        for (const double row : {window.y, window.y + window.height}) {
          double lon = 0, lat = 0;
          left.Localize(col, row, h, &lon, &lat);
          const EnuPoint p = frame.FromGeodetic({lon, lat, h});
          low = {std::min(low.east_m, p.east_m), std::min(low.north_m, p.north_m), std::min(low.up_m, p.up_m)};
          high = {std::max(high.east_m, p.east_m), std::max(high.north_m, p.north_m), std::max(high.up_m, p.up_m)};
        }
      }
    }
    const double we = 0.5 * (high.east_m - low.east_m), wn = 0.5 * (high.north_m - low.north_m);
    const double wu = 0.5 * (high.up_m - low.up_m) + 10.0;
    auto map =
        std::make_unique<LocalMapProjection>(frame, crs, EnuPoint{low.east_m - we, low.north_m - wn, low.up_m - wu},
                                             EnuPoint{high.east_m + we, high.north_m + wn, high.up_m + wu});
    if (map->max_error_m() < kLocalMapBoundM) return map;
  } catch (const Error&) {
  }
  return nullptr;
}

// A row's points for RefineOnRpcs, in pixel order.
struct RowIntersections {
  std::vector<std::int64_t> slot;  // the point's place among the row's valid disparities
  std::vector<int> u;
  std::vector<double> left_col, left_row, right_col, right_row, lon, lat, h, distance, angle;
  std::vector<std::uint8_t> ok;

  void Clear() {
    for (std::vector<double>* v : {&left_col, &left_row, &right_col, &right_row, &lon, &lat, &h, &distance, &angle}) {
      v->clear();
    }
    u.clear();
    slot.clear();
  }
  void Push(std::int64_t k, int column, const Eigen::Vector2d& p, const Eigen::Vector2d& q, const GeodeticPoint& g,
            double d, double a) {
    slot.push_back(k);
    u.push_back(column);
    left_col.push_back(p.x());
    left_row.push_back(p.y());
    right_col.push_back(q.x());
    right_row.push_back(q.y());
    lon.push_back(g.lon_deg);
    lat.push_back(g.lat_deg);
    h.push_back(g.h_m);
    distance.push_back(d);
    angle.push_back(a);
  }
  internal::RpcIntersections Points() {
    ok.resize(u.size());
    return {left_col.data(), left_row.data(), right_col.data(), right_row.data(), lon.data(),
            lat.data(),      h.data(),        ok.data(),        u.size()};
  }
};

struct RowPoints {
  std::int64_t valid = 0, kept = 0, dropped_residual = 0, dropped_angle = 0, dropped_numerical = 0;
};

}  // namespace

bool TriangulationOptions::Check(std::string* why) const {
  if (!(min_intersection_deg < 90)) return CheckFailed(why, "min_intersection_deg must be below 90");
  return CheckFieldRanges(*this, why);
}

PairProjections FitPairProjections(const RpcModel& left, const RpcModel& right, const ImageWindow& left_window,
                                   const ImageWindow& right_window, double min_h_m, double max_h_m,
                                   const TriangulationOptions& options) {
  const double margin = FitHeightMargin(min_h_m, max_h_m);
  const double hmin = min_h_m - margin, hmax = max_h_m + margin;
  const double hmid = 0.5 * (hmin + hmax);
  double lon0 = 0, lat0 = 0;
  left.Localize(left_window.x + 0.5 * left_window.width, left_window.y + 0.5 * left_window.height, hmid, &lon0, &lat0);
  const LocalEnuFrame frame({lon0, lat0, hmid});
  ProjectionFitOptions fit_options;
  fit_options.grid_size = options.projection_grid;
  return {FitProjection(left, left_window, hmin, hmax, frame, fit_options),
          FitProjection(right, right_window, hmin, hmax, frame, fit_options)};
}

namespace {

void CheckTriangulationInputs(const StereoGeometry& geometry, ImageView<const float> disparity,
                              const TriangulationLayers& layers, const TriangulationOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "triangulation options: " + why);
  if (!geometry.left || !geometry.right) throw Error(ErrorCategory::kInvalidInput, "triangulation: no cameras");
  if (!(geometry.min_h_m <= geometry.max_h_m) || !std::isfinite(geometry.min_h_m) || !std::isfinite(geometry.max_h_m)) {
    throw Error(ErrorCategory::kInvalidInput, "triangulation: the height range is empty or not finite");
  }
  CheckLayer(layers.labels.width, layers.labels.height, disparity.width, disparity.height, "label");
  CheckLayer(layers.intensity.width, layers.intensity.height, disparity.width, disparity.height, "intensity");
  CheckLayer(layers.confidence.width, layers.confidence.height, disparity.width, disparity.height, "confidence");
}

// The full-image window of a box of pixels, one pixel wider on each side, at least 2 x 2.
ImageWindow WindowOfBox(const Eigen::AlignedBox2d& box) {
  const Eigen::Vector2d lo = box.min().array().floor() - 1.0;
  const Eigen::Vector2d hi = box.max().array().ceil() + 1.0;
  return ImageWindow{lo.x(), lo.y(), std::max(2.0, hi.x() - lo.x() + 1), std::max(2.0, hi.y() - lo.y() + 1)};
}

// What every row of a triangulation reads, and where it writes its points: each row's points go
// straight into the cloud, at most one a valid disparity from the row's offset.
struct RowTriangulation {
  ImageView<const float> disparity;
  const TriangulationLayers* layers = nullptr;
  const TriangulationOptions* options = nullptr;
  const StereoGeometry* geometry = nullptr;
  Eigen::Matrix3d left_inverse, right_inverse;
  const ProjectionFit* left_fit = nullptr;
  const ProjectionFit* right_fit = nullptr;
  const LocalEnuFrame* frame = nullptr;
  const LocalMapProjection* map_projection = nullptr;  // may be null
  bool geodetic_fit = false;                           // its geodetic cubic starts the RPC refinement
  bool on_rpc = false;
  const ProjectedCrs* crs = nullptr;
  std::uint16_t pair_id = 0;
  const std::vector<std::size_t>* offsets = nullptr;
  PointCloud* cloud = nullptr;
  std::vector<float>* angles = nullptr;
  std::vector<std::uint8_t>* kept = nullptr;
  std::vector<std::int32_t>* sources = nullptr;  // null without pixels

  // The slot of the row's k-th valid disparity.
  void Add(int v, std::int64_t k, int u, const MapPoint& e, double h_m, double distance, double angle,
           RowPoints* out) const {
    const std::uint8_t label = layers->labels.empty() ? kNoLabel : layers->labels(u, v);
    const float intensity = layers->intensity.empty() ? 0.0f : layers->intensity(u, v);
    const float confidence = layers->confidence.empty() ? 1.0f : layers->confidence(u, v);
    const std::size_t i = (*offsets)[static_cast<std::size_t>(v)] + static_cast<std::size_t>(k);
    cloud->Set(i, e.easting_m, e.northing_m, h_m, label, intensity, confidence, static_cast<float>(distance), pair_id);
    (*angles)[i] = static_cast<float>(angle);
    if (sources != nullptr) (*sources)[i] = v * disparity.width + u;
    (*kept)[i] = 1;
    ++out->kept;
  }

  // Row v's points: intersected on the 3x4 projections, mapped through the map's cubic (else the
  // CRS), or on the RPCs refined together in *refine.
  void Row(int v, RowIntersections* refine, RowPoints* out) const {
    const float* d = disparity.row(v);
    refine->Clear();
    for (int u = 0; u < disparity.width; ++u) {
      if (!std::isfinite(d[u])) continue;
      const std::int64_t slot = out->valid++;
      const Eigen::Vector2d p = Apply(left_inverse, u, v);
      const Eigen::Vector2d q = Apply(right_inverse, u - d[u], v);
      Ray a, b;
      Eigen::Vector3d X;
      double distance = 0, angle = 0;
      if (!RayOf(left_fit->P, p, &a) || !RayOf(right_fit->P, q, &b) || !Intersect(a, b, &X, &distance, &angle)) {
        ++out->dropped_numerical;
        continue;
      }
      if (angle < options->min_intersection_deg) {
        ++out->dropped_angle;
        continue;
      }
      if (distance > options->max_residual_m) {
        ++out->dropped_residual;
        continue;
      }
      const EnuPoint enu{X.x(), X.y(), X.z()};
      MapPoint e;
      GeodeticPoint g;
      const bool mapped = map_projection && map_projection->Contains(enu);
      if (on_rpc) {
        const bool from_fit = mapped && geodetic_fit;
        refine->Push(slot, u, p, q, from_fit ? map_projection->Geodetic(enu) : frame->ToGeodetic(enu), distance, angle);
        continue;
      }
      if (mapped) {
        map_projection->Map(enu, &e.easting_m, &e.northing_m, &g.h_m);
      } else {
        g = frame->ToGeodetic(enu);
        e = crs->Forward(g.lon_deg, g.lat_deg);
      }
      Add(v, slot, u, e, g.h_m, distance, angle, out);
    }
    if (on_rpc) Refined(v, refine, out);
  }

  // The row's points refined on the RPCs, back into the frame (a closed form) and through the map's
  // cubic, else the CRS itself.
  void Refined(int v, RowIntersections* refine, RowPoints* out) const {
    RefineOnRpcs(*geometry->left, *geometry->right, refine->Points());
    for (std::size_t i = 0; i < refine->u.size(); ++i) {
      if (!refine->ok[i]) {
        ++out->dropped_numerical;
        continue;
      }
      const GeodeticPoint g{refine->lon[i], refine->lat[i], refine->h[i]};
      const EnuPoint enu = frame->FromGeodetic(g);
      MapPoint e;
      if (map_projection && map_projection->Contains(enu)) {
        double h_m = 0;
        map_projection->Map(enu, &e.easting_m, &e.northing_m, &h_m);
      } else {
        e = crs->Forward(g.lon_deg, g.lat_deg);
      }
      Add(v, refine->slot[i], refine->u[i], e, g.h_m, refine->distance[i], refine->angle[i], out);
    }
  }
};

// Removes the slots of dropped points from the cloud and its side lists.
void CompactKept(const std::vector<std::uint8_t>& kept, PointCloud* cloud, std::vector<float>* angles,
                 std::vector<std::int32_t>* sources) {
  cloud->KeepIf(kept);
  std::size_t out = 0;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (!kept[i]) continue;
    (*angles)[out] = (*angles)[i];
    if (sources != nullptr) (*sources)[out] = (*sources)[i];
    ++out;
  }
  angles->resize(out);
  if (sources != nullptr) sources->resize(out);
}

}  // namespace

PointCloud TriangulateDisparity(const StereoGeometry& geometry, ImageView<const float> disparity,
                                const ProjectedCrs& crs, std::uint16_t pair_id, const TriangulationLayers& layers,
                                const TriangulationOptions& options, TriangulationSummary* summary,
                                std::vector<std::int32_t>* pixels) {
  const auto start = std::chrono::steady_clock::now();
  CheckTriangulationInputs(geometry, disparity, layers, options);
  RowTriangulation t;
  t.left_inverse = geometry.left_map.inverse();
  t.right_inverse = geometry.right_map.inverse();
  if (!t.left_inverse.allFinite() || !t.right_inverse.allFinite()) {
    throw Error(ErrorCategory::kInvalidInput, "triangulation: a rectifying map is singular");
  }

  // The full-image windows the valid pixels cover, for the projection fits.
  Eigen::AlignedBox2d left_box, right_box;
  for (int v = 0; v < disparity.height; ++v) {
    const float* d = disparity.row(v);
    for (int u = 0; u < disparity.width; ++u) {
      if (!std::isfinite(d[u])) continue;
      left_box.extend(Apply(t.left_inverse, u, v));
      right_box.extend(Apply(t.right_inverse, u - d[u], v));
    }
  }
  TriangulationSummary local;
  PointCloud cloud;
  cloud.crs = crs;
  if (left_box.isEmpty()) {
    local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (summary) *summary = local;
    if (pixels != nullptr) pixels->clear();
    return cloud;
  }
  const PairProjections fits = FitPairProjections(*geometry.left, *geometry.right, WindowOfBox(left_box),
                                                  WindowOfBox(right_box), geometry.min_h_m, geometry.max_h_m, options);
  local.left_fit_max_px = fits.left.summary.max_px;
  local.right_fit_max_px = fits.right.summary.max_px;
  // TriangulationOptions::rpc_above_fit_px: a camera approximation worse than asked for is not used alone.
  local.refined_on_rpc =
      options.refine_on_rpc || (options.rpc_above_fit_px > 0 &&
                                std::max(local.left_fit_max_px, local.right_fit_max_px) > options.rpc_above_fit_px);
  // The exact chain's cubics over the job's box: the map coordinates of the points, and on the RPCs
  // the geodetic start of each point's refinement.
  const std::unique_ptr<LocalMapProjection> map_projection =
      JobMapProjection(*geometry.left, WindowOfBox(left_box), geometry.min_h_m, geometry.max_h_m, fits.left.frame, crs);

  // The slots of dropped points are removed after.
  std::vector<RowPoints> rows(static_cast<std::size_t>(disparity.height));
  std::vector<std::size_t> offsets(static_cast<std::size_t>(disparity.height) + 1, 0);
  for (int v = 0; v < disparity.height; ++v) {
    const float* d = disparity.row(v);
    std::size_t valid = 0;
    for (int u = 0; u < disparity.width; ++u) valid += std::isfinite(d[u]) ? 1 : 0;
    offsets[static_cast<std::size_t>(v) + 1] = offsets[static_cast<std::size_t>(v)] + valid;
  }
  cloud.Resize(offsets.back());
  std::vector<float> angles(offsets.back());
  std::vector<std::uint8_t> kept(offsets.back(), 0);
  std::vector<std::int32_t> sources(pixels != nullptr ? offsets.back() : 0);
  t.disparity = disparity;
  t.layers = &layers;
  t.options = &options;
  t.geometry = &geometry;
  t.left_fit = &fits.left;
  t.right_fit = &fits.right;
  t.frame = &fits.left.frame;
  t.map_projection = map_projection.get();
  t.geodetic_fit = map_projection && map_projection->max_geodetic_error_m() < kLocalMapBoundM;
  t.on_rpc = local.refined_on_rpc;
  t.crs = &crs;
  t.pair_id = pair_id;
  t.offsets = &offsets;
  t.cloud = &cloud;
  t.angles = &angles;
  t.kept = &kept;
  t.sources = pixels != nullptr ? &sources : nullptr;
  std::string failure;
  LoopFailure other_failure;  // anything else thrown in the region (memory), rethrown after it
#pragma omp parallel
  {
    RowIntersections refine;  // on the RPCs: a row's points, refined together
#pragma omp for schedule(dynamic, 8)
    for (int v = 0; v < disparity.height; ++v)
      other_failure.Run([&] {
        try {
          t.Row(v, &refine, &rows[static_cast<std::size_t>(v)]);
        } catch (const Error& error) {
#pragma omp critical(satstereo_triangulation_failure)
          if (failure.empty()) failure = error.what();
        }
      });
  }
  other_failure.Rethrow();
  if (!failure.empty()) throw Error(ErrorCategory::kInvalidInput, "triangulation: " + failure);

  std::int64_t total = 0;
  for (const RowPoints& r : rows) {
    total += r.kept;
    local.valid_disparities += r.valid;
    local.dropped_residual += r.dropped_residual;
    local.dropped_angle += r.dropped_angle;
    local.dropped_numerical += r.dropped_numerical;
  }
  if (total < static_cast<std::int64_t>(cloud.size())) CompactKept(kept, &cloud, &angles, t.sources);
  if (pixels != nullptr) *pixels = std::move(sources);
  local.triangulated = static_cast<std::int64_t>(cloud.size());
  local.median_residual_m = Median(cloud.residual_m);
  local.median_intersection_deg = Median(std::move(angles));
  local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (summary) *summary = local;
  return cloud;
}

}  // namespace satstereo
