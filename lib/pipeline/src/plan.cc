#include "satstereo/pipeline/plan.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <set>
#include <tuple>

#include "dense_heights.h"
#include "ground_windows.h"
#include "input_fingerprint.h"
#include "run_inputs.h"
#include "satstereo/core/calendar.h"
#include "satstereo/core/error.h"
#include "satstereo/core/invocation.h"
#include "satstereo/core/log.h"
#include "satstereo/core/loop_failure.h"
#include "satstereo/core/version.h"
#include "satstereo/mvs/pair_selection_json.h"
#include "satstereo/mvs/triangulation.h"
#include "satstereo/mvs/vertical_datum.h"
#include "satstereo/pipeline/threads.h"
#include "satstereo/rectify/pointing_correction.h"
#include "satstereo/rectify/rectify_tile.h"
#include "satstereo/rpc/projection_fit.h"
#include "stage_clock.h"

namespace satstereo {

namespace {

namespace fs = std::filesystem;
using Clock = internal::StageClock;
using internal::RunInputs;
using internal::SecondsSince;
using internal::WindowOf;

MapBounds MapBoundsOf(const GroundVolume& v, const ProjectedCrs& crs) {
  MapBounds b{1e300, 1e300, -1e300, -1e300};
  for (int i = 0; i <= 8; ++i) {
    for (int j = 0; j <= 8; ++j) {
      if (i != 0 && i != 8 && j != 0 && j != 8) continue;
      const double lon = v.min_lon_deg + (v.max_lon_deg - v.min_lon_deg) * i / 8.0;
      const double lat = v.min_lat_deg + (v.max_lat_deg - v.min_lat_deg) * j / 8.0;
      const MapPoint p = crs.Forward(lon, lat);
      b.min_e = std::min(b.min_e, p.easting_m);
      b.max_e = std::max(b.max_e, p.easting_m);
      b.min_n = std::min(b.min_n, p.northing_m);
      b.max_n = std::max(b.max_n, p.northing_m);
    }
  }
  return b;
}

GroundVolume LonLatOf(const MapBounds& b, const ProjectedCrs& crs, double min_h, double max_h) {
  GroundVolume v{1e300, -1e300, 1e300, -1e300, min_h, max_h};
  for (const auto& [e, n] : {std::pair{b.min_e, b.min_n}, {b.max_e, b.min_n}, {b.min_e, b.max_n}, {b.max_e, b.max_n}}) {
    double lon = 0, lat = 0;
    crs.Inverse({e, n}, &lon, &lat);
    v.min_lon_deg = std::min(v.min_lon_deg, lon);
    v.max_lon_deg = std::max(v.max_lon_deg, lon);
    v.min_lat_deg = std::min(v.min_lat_deg, lat);
    v.max_lat_deg = std::max(v.max_lat_deg, lat);
  }
  return v;
}

// The AOI in the output CRS (bounds of the lon/lat box's edges) and that CRS.
struct Aoi {
  ProjectedCrs crs;
  MapBounds map;
  GroundVolume lonlat;
};

// PipelineConfig::roi_px: the lon/lat box of the ground the first image's pixel window sees between
// the heights (its border, 8 points a side, localized at both).
GroundVolume RoiFootprint(const ViewInfo& v, const std::array<double, 4>& roi, double min_h, double max_h) {
  const double x0 = roi[0], y0 = roi[1], x1 = std::min<double>(roi[0] + roi[2], v.width);
  const double y1 = std::min<double>(roi[1] + roi[3], v.height);
  if (!(x0 < x1 && y0 < y1)) {
    throw Error(ErrorCategory::kNoOverlap, v.name + ": roi_px lies outside the image (" + std::to_string(v.width) +
                                               " x " + std::to_string(v.height) + " px)");
  }
  GroundVolume g{1e300, -1e300, 1e300, -1e300, min_h, max_h};
  constexpr int kSteps = 8;
  for (int k = 0; k <= kSteps; ++k) {
    const double f = static_cast<double>(k) / kSteps;
    const double border[4][2] = {
        {x0 + f * (x1 - x0), y0}, {x0 + f * (x1 - x0), y1}, {x0, y0 + f * (y1 - y0)}, {x1, y0 + f * (y1 - y0)}};
    for (const auto& p : border) {
      for (const double h : {min_h, max_h}) {
        double lon = 0, lat = 0;
        v.rpc.Localize(p[0], p[1], h, &lon, &lat);
        g.min_lon_deg = std::min(g.min_lon_deg, lon);
        g.max_lon_deg = std::max(g.max_lon_deg, lon);
        g.min_lat_deg = std::min(g.min_lat_deg, lat);
        g.max_lat_deg = std::max(g.max_lat_deg, lat);
      }
    }
  }
  return g;
}

// A CRS other than UTM is used in its area of use only: far outside it a projection's scale and
// its datum shift are what nobody chose (UTM refuses points too far from its zone by itself).
void CheckAreaOfUse(const ProjectedCrs& crs, double lon, double lat) {
  // A UTM zone's area of use is its hemisphere too (EPSG:327zz, lat -80 to 0): the longitudes are
  // GeodeticToUtm's to refuse.
  if (const std::optional<UtmZone>& zone = crs.utm(); zone && zone->zone != 0 && (zone->north ? lat < 0 : lat > 0)) {
    char centre[80];
    std::snprintf(centre, sizeof(centre), "(lon %.4f, lat %.4f)", lon, lat);
    throw Error(ErrorCategory::kInvalidInput,
                "the AOI's centre " + std::string(centre) + " is outside the area of use of " + crs.Name() + ": the " +
                    (zone->north ? "northern" : "southern") +
                    " hemisphere (use EPSG:" + std::to_string((zone->north ? 32700 : 32600) + zone->zone) + ")");
  }
  const std::optional<AreaOfUse>& area = crs.area_of_use();
  if (!area || area->Contains(lon, lat)) return;
  char box[160];
  std::snprintf(box, sizeof(box), " (lon %.3f to %.3f, lat %.3f to %.3f)", area->west_deg, area->east_deg,
                area->south_deg, area->north_deg);
  char centre[80];
  std::snprintf(centre, sizeof(centre), "(lon %.4f, lat %.4f)", lon, lat);
  std::string name = area->name;
  while (!name.empty() && name.back() == '.') name.pop_back();
  throw Error(ErrorCategory::kInvalidInput, "the AOI's centre " + std::string(centre) +
                                                " is outside the area of use of " + crs.Name() + ": " + name + box);
}

Aoi ResolveAoi(const PipelineConfig& c, const std::vector<ViewInfo>& views, double min_h, double max_h) {
  Aoi aoi;
  if (c.aoi_map) {
    aoi.crs = ProjectedCrs::FromEpsg(c.epsg);
    const auto& a = *c.aoi_map;
    aoi.map = {a[0], a[1], a[2], a[3]};
    aoi.lonlat = LonLatOf(aoi.map, aoi.crs, min_h, max_h);
    CheckAreaOfUse(aoi.crs, 0.5 * (aoi.lonlat.min_lon_deg + aoi.lonlat.max_lon_deg),
                   0.5 * (aoi.lonlat.min_lat_deg + aoi.lonlat.max_lat_deg));
    return aoi;
  }
  if (c.aoi_lonlat) {
    const auto& a = *c.aoi_lonlat;
    aoi.lonlat = GroundVolume{a[0], a[2], a[1], a[3], min_h, max_h};
  } else if (c.roi_px) {
    aoi.lonlat = RoiFootprint(views.front(), *c.roi_px, min_h, max_h);
  } else {
    aoi.lonlat = StereoFootprint(views, 0.5 * (min_h + max_h), min_h, max_h);
  }
  const double lon = 0.5 * (aoi.lonlat.min_lon_deg + aoi.lonlat.max_lon_deg);
  const double lat = 0.5 * (aoi.lonlat.min_lat_deg + aoi.lonlat.max_lat_deg);
  aoi.crs = c.epsg ? ProjectedCrs::FromEpsg(c.epsg) : ProjectedCrs(UtmZoneOf(lon, lat));
  CheckAreaOfUse(aoi.crs, lon, lat);
  aoi.map = MapBoundsOf(aoi.lonlat, aoi.crs);
  return aoi;
}

// Ground distance of one pixel of the first image at the AOI centre.
double GroundSampleDistance(const ViewInfo& v, const GroundVolume& aoi) {
  const double lon = 0.5 * (aoi.min_lon_deg + aoi.max_lon_deg), lat = 0.5 * (aoi.min_lat_deg + aoi.max_lat_deg);
  const double h = 0.5 * (aoi.min_h_m + aoi.max_h_m);
  const ImagePoint p = v.rpc.Project(lon, lat, h);
  double lon1 = 0, lat1 = 0, lon2 = 0, lat2 = 0;
  v.rpc.Localize(p.col + 1, p.row, h, &lon1, &lat1);
  v.rpc.Localize(p.col, p.row + 1, h, &lon2, &lat2);
  const double m_lat = 111320.0, m_lon = 111320.0 * std::cos(lat * std::numbers::pi / 180);
  const double gx = std::hypot((lon1 - lon) * m_lon, (lat1 - lat) * m_lat);
  const double gy = std::hypot((lon2 - lon) * m_lon, (lat2 - lat) * m_lat);
  return std::sqrt(gx * gy);
}

// The pairs to match: the given list (with their figures, each unordered pair once), else the
// selection's; `ranked` gets every pair's figures for the report.
std::vector<PairFigures> ChoosePairs(const PipelineConfig& config, const std::vector<ViewInfo>& views,
                                     const GroundVolume& aoi, PairSelection* ranked_out) {
  PairSelectionOptions selection = config.selection;
  if (!config.pairs.empty()) selection.max_pairs = 0;
  *ranked_out = SelectPairs(views, aoi, selection);
  const PairSelection& ranked = *ranked_out;
  std::vector<PairFigures> pairs;
  if (!config.pairs.empty()) {
    for (const auto& p : config.pairs) {
      for (const PairFigures& f : ranked.pairs) {
        if ((f.first == p[0] && f.second == p[1]) || (f.first == p[1] && f.second == p[0])) {
          PairFigures chosen = f;
          chosen.first = p[0];
          chosen.second = p[1];
          chosen.selected = true;
          chosen.reason = "given";
          pairs.push_back(chosen);
        }
      }
    }
  } else {
    for (const int k : ranked.selected) pairs.push_back(ranked.pairs[static_cast<std::size_t>(k)]);
  }
  if (pairs.empty()) {
    std::string reasons;
    bool overlap = true;
    for (const PairFigures& f : ranked.pairs) {
      reasons += (reasons.empty() ? "" : "; ") + views[f.first].name + " + " + views[f.second].name + ": " + f.reason;
      overlap = overlap && f.reason.rfind("overlap", 0) == 0;
    }
    throw Error(overlap ? ErrorCategory::kNoOverlap : ErrorCategory::kDegenerateGeometry,
                "no usable pair of images: " + reasons);
  }
  return pairs;
}

// The pair whose SIFT matches give the scene's heights: the best one of the selection (the heights
// are the scene's, whichever pairs are matched), else the first given pair, else (the footprints
// measured at wrong heights can hide every overlap) the pair with the most overlap and enough
// parallax. None when no two images overlap at all.
std::optional<std::array<int, 2>> HeightPair(const PipelineConfig& config, const std::vector<ViewInfo>& views,
                                             const GroundVolume& aoi) {
  const PairSelection ranked = SelectPairs(views, aoi, config.selection);
  if (!ranked.selected.empty()) {
    const PairFigures& f = ranked.pairs[static_cast<std::size_t>(ranked.selected.front())];
    return std::array<int, 2>{f.first, f.second};
  }
  if (!config.pairs.empty()) return config.pairs.front();
  const PairFigures* best = nullptr;
  for (const PairFigures& f : ranked.pairs) {
    if (f.overlap > 0 && f.intersection_deg >= config.selection.min_intersection_deg &&
        (!best || f.overlap > best->overlap)) {
      best = &f;
    }
  }
  if (!best) return std::nullopt;
  return std::array<int, 2>{best->first, best->second};
}

// The windows of the AOI whose matches give the scene's heights: the AOI's window of the left image
// when it is at most kHeightWindowPx on a side (the ZY-3 and Pleiades AOIs: 768 x 384 and 791 x 821 px),
// else up to 3 x 3 windows of at most that side spread over it: a tiling of equal windows while that
// covers it (the demo's 1,400 px AOI: 2 x 2 windows of 700 px), else windows at its corners, the middles
// of its edges and its centre, so that planning reads the same pixels, and needs the same memory, for a
// district or a city. Empty for an empty window.
constexpr int kHeightWindowPx = 1024;
std::vector<PixelWindow> HeightWindows(const PixelWindow& aoi) {
  if (aoi.width == 0) return {};
  if (aoi.width <= kHeightWindowPx && aoi.height <= kHeightWindowPx) return {aoi};
  const auto count = [](int side) { return std::min(3, (side + kHeightWindowPx - 1) / kHeightWindowPx); };
  const int nx = count(aoi.width), ny = count(aoi.height);
  const int w = std::min(kHeightWindowPx, (aoi.width + nx - 1) / nx);
  const int h = std::min(kHeightWindowPx, (aoi.height + ny - 1) / ny);
  std::vector<PixelWindow> windows;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int x = nx == 1 ? aoi.x : aoi.x + static_cast<int>(static_cast<std::int64_t>(aoi.width - w) * i / (nx - 1));
      const int y =
          ny == 1 ? aoi.y : aoi.y + static_cast<int>(static_cast<std::int64_t>(aoi.height - h) * j / (ny - 1));
      windows.push_back({x, y, w, h});
    }
  }
  return windows;
}

// RobustHeightRange for dense heights: their false matches are rarer than SIFT's but more numerous,
// so a height needs support in proportion (one in a thousand of them within a metre), and the
// thousandth at each end goes.
MatchHeightOptions DenseHeightOptions(const MatchHeightOptions& validity, std::size_t heights) {
  MatchHeightOptions o = validity;
  o.trim_fraction = 0.001;
  o.support_m = 1.0;
  o.min_support = std::max(2, static_cast<int>(heights / 1000));
  return o;
}

// The box in `crs` of what a window of the image sees between the heights.
std::array<double, 4> GroundBoxOf(const RpcModel& rpc, const PixelWindow& w, const ProjectedCrs& crs, double min_h,
                                  double max_h) {
  std::array<double, 4> box{1e300, 1e300, -1e300, -1e300};
  for (const double x : {static_cast<double>(w.x), static_cast<double>(w.x + w.width - 1)}) {
    for (const double y : {static_cast<double>(w.y), static_cast<double>(w.y + w.height - 1)}) {
      for (const double h : {min_h, max_h}) {
        double lon = 0, lat = 0;
        rpc.Localize(x, y, h, &lon, &lat);
        const MapPoint p = crs.Forward(lon, lat);
        box = {std::min(box[0], p.easting_m), std::min(box[1], p.northing_m), std::max(box[2], p.easting_m),
               std::max(box[3], p.northing_m)};
      }
    }
  }
  return box;
}

// Paths as the plan keeps them: absolute, so that any worker in any folder reads the same files.
std::string Absolute(const std::string& path) {
  if (path.empty()) return path;
  std::error_code ec;
  const fs::path p = fs::absolute(path, ec);
  return ec ? path : p.lexically_normal().string();
}

std::string AbsoluteImageSpec(const std::string& text) {
  const ImageSpec spec = ParseImageSpec(text);
  return spec.rpc_file.empty() ? Absolute(spec.image) : Absolute(spec.image) + ":" + Absolute(spec.rpc_file);
}

// Each job's certificate: the residuals of the two projections its triangulation fits
// (FitPairProjections) over windows that hold the job's: on the left, the square of the diagonal of
// the tile's window widened by the overlap (a rectified crop's bounding box maps back to at most
// that); on the right, the box of where the left square's rays fall between the plan's heights.
void CertifyEachJob(const RunInputs& in, RunPlan* plan) {
  const PipelineConfig& c = plan->config;
  const int n = static_cast<int>(plan->jobs.size());
  const auto clip = [](double x0, double y0, double x1, double y1, const ViewInfo& v) -> std::optional<ImageWindow> {
    x0 = std::max(0.0, std::floor(x0));
    y0 = std::max(0.0, std::floor(y0));
    x1 = std::min(v.width - 1.0, std::ceil(x1));
    y1 = std::min(v.height - 1.0, std::ceil(y1));
    if (x1 - x0 < 1 || y1 - y0 < 1) return std::nullopt;
    return ImageWindow{x0, y0, x1 - x0 + 1, y1 - y0 + 1};
  };
  LoopFailure failure;
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < n; ++k)
    failure.Run([&] {
      PlannedJob& job = plan->jobs[static_cast<std::size_t>(k)];
      const ViewInfo& left = in.views[static_cast<std::size_t>(job.first)];
      const ViewInfo& right = in.views[static_cast<std::size_t>(job.second)];
      const PixelWindow core =
          WindowOf(left.rpc, left.width, left.height, job.core_map, plan->grid.crs, plan->min_h, plan->max_h);
      if (core.width == 0) {
        job.camera_fit_max_px = std::numeric_limits<double>::quiet_NaN();  // the job will be "outside"
        return;
      }
      const PixelWindow w = internal::Widened(core, c.tile_overlap_px, left.width, left.height);
      const double cx = w.x + 0.5 * w.width, cy = w.y + 0.5 * w.height;
      const double half = 0.5 * std::hypot(w.width, w.height);
      std::optional<ImageWindow> lw = clip(cx - half, cy - half, cx + half, cy + half, left);
      std::optional<ImageWindow> rw;
      try {
        if (!lw) throw Error(ErrorCategory::kNoOverlap, "no left window");
        double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
        for (int i = 0; i <= 8; ++i) {
          for (int j = 0; j <= 8; ++j) {
            if (i != 0 && i != 8 && j != 0 && j != 8) continue;
            for (const double h : {plan->min_h, plan->max_h}) {
              double lon = 0, lat = 0;
              left.rpc.Localize(lw->x + lw->width * i / 8.0, lw->y + lw->height * j / 8.0, h, &lon, &lat);
              const ImagePoint p = right.rpc.Project(lon, lat, h);
              x0 = std::min(x0, p.col);
              y0 = std::min(y0, p.row);
              x1 = std::max(x1, p.col);
              y1 = std::max(y1, p.row);
            }
          }
        }
        rw = clip(x0, y0, x1, y1, right);
        if (!rw) throw Error(ErrorCategory::kNoOverlap, "no right window");
        const PairProjections fits =
            FitPairProjections(left.rpc, right.rpc, *lw, *rw, plan->min_h, plan->max_h, c.triangulation);
        job.camera_fit_max_px = std::max(fits.left.summary.max_px, fits.right.summary.max_px);
      } catch (const Error&) {
        job.camera_fit_max_px = std::numeric_limits<double>::infinity();  // no 3x4 fit: the RPCs then
      }
      job.triangulate_on_rpc = !c.triangulation.refine_on_rpc && job.camera_fit_max_px > plan->camera_fit_target_px;
    });
  failure.Rethrow();
}

// A city's plan holds too many jobs to fit each (two fits of a few milliseconds per job): each view
// is certified on a lattice of sampled tiles (the corners and edges of the AOI among them), over the
// square of the diagonal of its window of the tile (which holds a left window and the right windows
// of every pair), and a job takes the worse of its two views. An estimate, not a bound: the jobs
// enforce the target on their own fits (TriangulationOptions::rpc_above_fit_px).
void CertifyEachView(const RunInputs& in, int lattice, RunPlan* plan) {
  const PipelineConfig& c = plan->config;
  const MapBounds b = plan->grid.Bounds();
  const int nx = std::max(1, static_cast<int>(std::ceil((b.max_e - b.min_e) / plan->tile_m - 1e-9)));
  const int ny = static_cast<int>(plan->tiles.size()) / nx;
  std::vector<int> samples;
  for (int j = 0; j < lattice; ++j) {
    for (int i = 0; i < lattice; ++i) {
      samples.push_back((j * (ny - 1) / (lattice - 1)) * nx + i * (nx - 1) / (lattice - 1));
    }
  }
  std::sort(samples.begin(), samples.end());
  samples.erase(std::unique(samples.begin(), samples.end()), samples.end());
  std::vector<bool> used(in.views.size(), false);
  for (const PlannedJob& j : plan->jobs) used[j.first] = used[j.second] = true;
  const int views = static_cast<int>(in.views.size()), n = static_cast<int>(samples.size()) * views;
  std::vector<double> fit(static_cast<std::size_t>(n), 0.0);
  LoopFailure failure;
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < n; ++k)
    failure.Run([&] {
      const int v = k % views;
      if (!used[v]) return;
      const ViewInfo& view = in.views[static_cast<std::size_t>(v)];
      const PixelWindow core = WindowOf(view.rpc, view.width, view.height, plan->tiles[samples[k / views]],
                                        plan->grid.crs, plan->min_h, plan->max_h, 2);
      if (core.width == 0) return;
      const PixelWindow w = internal::Widened(core, c.tile_overlap_px, view.width, view.height);
      const double cx = w.x + 0.5 * w.width, cy = w.y + 0.5 * w.height, half = 0.5 * std::hypot(w.width, w.height);
      const double x0 = std::max(0.0, std::floor(cx - half)), y0 = std::max(0.0, std::floor(cy - half));
      const double x1 = std::min(view.width - 1.0, std::ceil(cx + half)),
                   y1 = std::min(view.height - 1.0, std::ceil(cy + half));
      ProjectionFitOptions options;
      options.grid_size = c.triangulation.projection_grid;
      try {
        fit[static_cast<std::size_t>(k)] =
            FitProjection(view.rpc, ImageWindow{x0, y0, x1 - x0 + 1, y1 - y0 + 1}, plan->min_h, plan->max_h, options)
                .summary.max_px;
      } catch (const Error&) {
        fit[static_cast<std::size_t>(k)] = std::numeric_limits<double>::infinity();
      }
    });
  failure.Rethrow();
  std::vector<double> per_view(in.views.size(), 0.0);
  for (int k = 0; k < n; ++k) per_view[k % views] = std::max(per_view[k % views], fit[static_cast<std::size_t>(k)]);
  for (PlannedJob& job : plan->jobs) {
    job.camera_fit_max_px = std::max(per_view[job.first], per_view[job.second]);
    job.triangulate_on_rpc = !c.triangulation.refine_on_rpc && job.camera_fit_max_px > plan->camera_fit_target_px;
  }
  plan->camera_certification = "each view on " + std::to_string(samples.size()) + " sampled tiles";
}

// Up to this many jobs each is certified on its own.
constexpr int kJobsCertifiedEach = 2048;

void CertifyJobs(const RunInputs& in, RunPlan* plan) {
  if (static_cast<int>(plan->jobs.size()) <= kJobsCertifiedEach) {
    CertifyEachJob(in, plan);
    plan->camera_certification = "each job";
  } else {
    CertifyEachView(in, 4, plan);
  }
}

// A job's memory, in MiB, estimated before any is run: its crops (the tile with its overlap, turned to
// the epipolar direction and widened by the range: 2.4 - 2.9 times the square on the city's jobs, 3
// here), each crop pixel holding about 100 bytes (two images, masks and labels, three disparity and
// confidence maps, intensity, up to one point of 39 bytes and its kept copy); then the larger of SIFT
// on one block of a crop (235 bytes per pixel it sees, SiftMatchOptions::block_px with its margins)
// and a strip of the least height the matcher accepts (8 rows and the overlaps) at 128 disparities.
double JobMemoryMb(const PipelineConfig& config, int tile_px) {
  const double side = tile_px + 2.0 * config.tile_overlap_px;
  const double crop_px = 3.0 * side * side;
  const double sift_side = SiftMatchOptions{}.block_px + 2.0 * kSiftBlockMarginPx;
  const double sift_bytes = 235.0 * std::min(crop_px, sift_side * sift_side);
  const double strip_bytes = (8.0 + 2 * 32) * std::sqrt(crop_px) * (3 * 128 + 24);
  return (100.0 * crop_px + std::max(sift_bytes, strip_bytes)) / 1048576.0;
}

// The jobs in flight must fit memory_budget_mb: a tile too large for it is refused here, not met as
// an allocation that fails in the middle of the run.
void CheckJobMemory(const PipelineConfig& config, int tile_px, int in_flight) {
  const double job_mb = JobMemoryMb(config, tile_px), need_mb = in_flight * job_mb;
  if (need_mb > config.memory_budget_mb) {
    char text[320];
    std::snprintf(text, sizeof(text),
                  "tiles of %d px need about %.0f MiB per job, %.0f MiB for the %d jobs in flight, more than "
                  "memory_budget_mb %d: give a smaller tile_size_px (or 0), fewer threads or a larger budget",
                  tile_px, job_mb, need_mb, in_flight, config.memory_budget_mb);
    throw Error(ErrorCategory::kOutOfMemoryBudget, text);
  }
}

void PlanFusionTiles(RunPlan* plan) {
  const std::vector<CellWindow> windows = FusionTiles(plan->grid, plan->config.fusion);
  for (std::size_t t = 0; t < windows.size(); ++t) {
    FusionTilePlan f;
    f.id = static_cast<int>(t);
    char name[32];
    std::snprintf(name, sizeof(name), "f%04zu", t);
    f.name = name;
    f.col0 = windows[t].col0;
    f.row0 = windows[t].row0;
    f.width = windows[t].width;
    f.height = windows[t].height;
    const MapBounds reach = FusionTileReach(plan->grid, windows[t], plan->config.fusion);
    for (const PlannedJob& j : plan->jobs) {
      const MapBounds core{j.core_map[0], j.core_map[1], j.core_map[2], j.core_map[3]};
      if (core.Intersects(reach)) f.jobs.push_back(j.id);
    }
    plan->fusion_tiles.push_back(std::move(f));
  }
}

}  // namespace

FusionPairs PlannedFusionPairs(const RunPlan& plan) {
  FusionPairs pairs;
  for (const PlannedPair& pair : plan.pairs) {
    const auto first = pair.dates[0] ? DaysOfIsoDateTime(*pair.dates[0]) : std::nullopt;
    const auto second = pair.dates[1] ? DaysOfIsoDateTime(*pair.dates[1]) : std::nullopt;
    pairs.days.push_back(first && second ? 0.5 * (*first + *second) : std::numeric_limits<double>::quiet_NaN());
    pairs.intersection_deg.push_back(pair.figures.intersection_deg);
  }
  return pairs;
}

std::array<double, 2> NeighbourHeights(const RunPlan& plan, const std::array<double, 4>& box) {
  double lo = 1e300, hi = -1e300, nearest = 1e300;
  const HeightWindow* closest = nullptr;
  const double cx = 0.5 * (box[0] + box[2]), cy = 0.5 * (box[1] + box[3]);
  for (const HeightWindow& w : plan.height_windows) {
    if (w.box[0] < box[2] && box[0] < w.box[2] && w.box[1] < box[3] && box[1] < w.box[3]) {
      lo = std::min(lo, w.min_h);
      hi = std::max(hi, w.max_h);
    }
    const double d = std::hypot(0.5 * (w.box[0] + w.box[2]) - cx, 0.5 * (w.box[1] + w.box[3]) - cy);
    if (d < nearest) {
      nearest = d;
      closest = &w;
    }
  }
  if (lo > hi && closest != nullptr) {
    lo = closest->min_h;
    hi = closest->max_h;
  }
  if (lo > hi) return {plan.min_h, plan.max_h};
  return {std::max(lo, plan.min_h), std::min(hi, plan.max_h)};
}

namespace {

// The configuration as the plan holds it: paths absolute, each pair once. Errors: kIo (a geoid grid
// that is not there).
void Normalize(PipelineConfig* config) {
  for (std::string& image : config->images) image = AbsoluteImageSpec(image);
  // A pair given again, in either order, would match the same views twice: each runs once.
  std::set<std::pair<int, int>> given;
  std::vector<std::array<int, 2>> unique;
  for (const auto& p : config->pairs) {
    if (given.insert({std::min(p[0], p[1]), std::max(p[0], p[1])}).second) unique.push_back(p);
  }
  if (unique.size() < config->pairs.size()) {
    LogWarning("pairs: " + std::to_string(config->pairs.size() - unique.size()) +
               " given again (in either order), each runs once");
    config->pairs = std::move(unique);
  }
  for (std::string& labels : config->labels) labels = Absolute(labels);
  config->dem = Absolute(config->dem);
  config->geoid = Absolute(config->geoid);
  if (config->vertical_datum != "ellipsoid" && config->vertical_datum != "egm96") {
    config->vertical_datum = Absolute(config->vertical_datum);
    if (!fs::is_regular_file(config->vertical_datum)) {
      throw Error(ErrorCategory::kIo, config->vertical_datum + ": vertical_datum: no such geoid grid");
    }
  }
  (void)VerticalDatum{config->vertical_datum}.GridPath();  // egm96's grid must be installed: said now, not at the end
}

// What every job would refuse, refused once here: the jobs resample 8- and 16-bit images and UInt8
// labels of their images' size.
void CheckPixelTypes(const PipelineConfig& config, const RunInputs& in) {
  for (const ImageSpec& spec : in.specs) {
    const PixelType type = RasterDataset(spec.image).pixel_type(1);
    if (type != PixelType::kUInt8 && type != PixelType::kUInt16) {
      throw Error(ErrorCategory::kInvalidInput, spec.image + ": band 1 is " + EnumName(type) +
                                                    "; the pipeline matches 8- or 16-bit images (UInt8, UInt16)");
    }
  }
  for (std::size_t i = 0; i < config.labels.size(); ++i) {
    const RasterDataset labels(config.labels[i]);
    if (labels.pixel_type(1) != PixelType::kUInt8) {
      throw Error(ErrorCategory::kInvalidInput, config.labels[i] + ": band 1 is " + EnumName(labels.pixel_type(1)) +
                                                    ", not UInt8: label images hold US3D codes");
    }
    if (labels.width() != in.views[i].width || labels.height() != in.views[i].height) {
      throw Error(ErrorCategory::kInvalidInput,
                  config.labels[i] + ": the label image is " + std::to_string(labels.width()) + " x " +
                      std::to_string(labels.height()) + ", its image " + std::to_string(in.views[i].width) + " x " +
                      std::to_string(in.views[i].height));
    }
  }
}

// Heights for the AOI and the windows: the given range, the DEM's range, or the RPCs' height
// offsets +- 100 m (SIFT gives the scene and each tile its own range later).
std::array<double, 2> FirstHeights(const PipelineConfig& config, const RunInputs& in) {
  if (config.height_range) return *config.height_range;
  if (in.dem) {
    // With a geoid, its range of undulation, until the tiles measure it.
    const double geoid = in.geoid ? 120 : 0;
    return {in.dem->min_h() - config.height_margin_m - geoid, in.dem->max_h() + config.height_margin_m + geoid};
  }
  double mean = 0;
  for (const ViewInfo& v : in.views) mean += v.rpc.height_off / static_cast<double>(in.views.size());
  return {mean - 100, mean + 100};
}

// What SIFT and dense matching found over the AOI's windows (HeightsFromSift).
struct WindowHeights {
  std::vector<PointMatch> matches;                                   // of the one window, when there is one
  std::vector<double> pooled;                                        // every window's dense heights, sorted
  std::vector<std::pair<PixelWindow, std::array<double, 2>>> found;  // each window's own range
  std::vector<int> found_matches;                                    // and its heights with support
  std::string failure;                                               // the last window's error
};

// SIFT's heights of every window of the pair, pooled, are the hint (the heights given when SIFT
// finds too few); each window's dense match at a quarter of the resolution confirms or widens it
// (dense_heights.h) and gives the window's heights.
// `robust`: the pair's RpcHeightValidity.
WindowHeights MeasureWindows(const RunInputs& in, const std::array<int, 2>& pair, const MatchHeightOptions& robust,
                             TileRectifyRequest q, const std::vector<PixelWindow>& windows,
                             const std::array<double, 2>& heights) {
  const ViewInfo& l = in.views[static_cast<std::size_t>(pair[0])];
  const ViewInfo& r = in.views[static_cast<std::size_t>(pair[1])];
  const RasterDataset li(in.specs[static_cast<std::size_t>(pair[0])].image);
  const RasterDataset ri(in.specs[static_cast<std::size_t>(pair[1])].image);
  // SIFT's heights with support (RobustHeightRange: a false match stands alone where true ones
  // gather), pooled over the windows so that one window's false matches are a small share; every
  // window's dense heights pooled likewise.
  WindowHeights out;
  std::vector<double> sift;
  for (const PixelWindow& w : windows) {
    q.tile = w;
    try {
      const RectifiedTile estimate = RectifyTile(li, ri, l.rpc, r.rpc, q);
      if (windows.size() == 1) out.matches = estimate.image_matches;
      sift.insert(sift.end(), estimate.sift_heights.begin(), estimate.sift_heights.end());
    } catch (const Error& e) {
      if (e.category() != ErrorCategory::kNoOverlap) throw;
      out.failure = e.what();
    }
  }
  const std::array<double, 2> hint = RobustHeightRange(sift, robust).value_or(heights);
  for (const PixelWindow& w : windows) {
    try {
      const internal::DenseHeights dense = internal::MeasureHeightsDensely(li, ri, l.rpc, r.rpc, w, hint[0], hint[1],
                                                                           robust.valid_min_h_m, robust.valid_max_h_m);
      out.pooled.insert(out.pooled.end(), dense.heights.begin(), dense.heights.end());
      int counted = 0;
      if (const auto own =
              RobustHeightRange(dense.heights, DenseHeightOptions(robust, dense.heights.size()), &counted)) {
        out.found.push_back({w, *own});
        out.found_matches.push_back(counted);
      }
    } catch (const Error& e) {
      out.failure = e.what();
    }
  }
  std::sort(out.pooled.begin(), out.pooled.end());
  return out;
}

// Heights when none are given: SIFT matches of one pair over the AOI (HeightWindows), into *heights,
// the plan's height source, pair, matches and windows. The RPCs' height offsets can be far from the
// scene (cropped or refitted RPCs), which moves every footprint: the AOI is measured again with the
// heights found.
void HeightsFromSift(const PipelineConfig& config, const RunInputs& in, Aoi* aoi, std::array<double, 2>* heights,
                     RunPlan* plan) {
  const std::optional<std::array<int, 2>> pair = HeightPair(config, in.views, aoi->lonlat);
  if (!pair) return;
  const ViewInfo& l = in.views[static_cast<std::size_t>((*pair)[0])];
  const ViewInfo& r = in.views[static_cast<std::size_t>((*pair)[1])];
  const std::array<double, 4> box{aoi->map.min_e, aoi->map.min_n, aoi->map.max_e, aoi->map.max_n};
  TileRectifyRequest q;
  q.tile = WindowOf(l.rpc, l.width, l.height, box, aoi->crs, l.rpc.height_off - l.rpc.height_scale,
                    l.rpc.height_off + l.rpc.height_scale);
  q.has_height_range = false;
  q.dem_margin_m = config.height_margin_m;
  q.correct_pointing = false;
  q.crops = false;
  const std::vector<PixelWindow> windows = HeightWindows(q.tile);
  const MatchHeightOptions robust = RpcHeightValidity(l.rpc, r.rpc);
  WindowHeights measured = MeasureWindows(in, *pair, robust, q, windows, *heights);
  if (windows.size() == 1) plan->height_matches = std::move(measured.matches);
  int counted = 0;
  const auto range = RobustHeightRange(measured.pooled, DenseHeightOptions(robust, measured.pooled.size()), &counted);
  if (!range) {
    if (!windows.empty())
      LogWarning("scene heights from SIFT failed, using the RPCs' height offsets: " + measured.failure);
    return;
  }
  const double margin = config.height_margin_m;
  *heights = {(*range)[0] - margin, (*range)[1] + margin};
  char text[200];
  std::snprintf(text, sizeof(text),
                "run: SIFT's heights on %zu window%s of the AOI confirmed by dense matching at 1/4 "
                "resolution, %zu heights pooled, %d with support, with a margin of %.1f m",
                windows.size(), windows.size() == 1 ? "" : "s", measured.pooled.size(), counted, margin);
  plan->height_source = std::string(text) + " (" + l.name + " + " + r.name + ")";
  plan->jobs_use_run_heights = windows.size() == 1;  // refined per tile when there are several
  plan->height_pair = *pair;
  *aoi = ResolveAoi(config, in.views, (*heights)[0], (*heights)[1]);
  for (std::size_t k = 0; k < measured.found.size(); ++k) {
    HeightWindow hw;
    hw.box = GroundBoxOf(l.rpc, measured.found[k].first, aoi->crs, (*heights)[0], (*heights)[1]);
    hw.min_h = std::max(measured.found[k].second[0] - margin, (*heights)[0]);
    hw.max_h = std::min(measured.found[k].second[1] + margin, (*heights)[1]);
    hw.matches = measured.found_matches[k];
    plan->height_windows.push_back(hw);
  }
}

// The pairs to match over the AOI (plan->pairs) and every pair with its reason (pairs_considered).
// Errors: kNoOverlap (no image sees the AOI), kDegenerateGeometry (no usable pair).
std::vector<PairFigures> PlanPairs(const RunInputs& in, const Aoi& aoi, RunPlan* plan) {
  const PipelineConfig& config = plan->config;
  bool seen = false;
  for (const ViewInfo& v : in.views) {
    const std::vector<bool> mask = FootprintMask(v.rpc, v.width, v.height, aoi.lonlat);
    seen = seen || std::count(mask.begin(), mask.end(), true) > 0;
  }
  if (!seen) throw Error(ErrorCategory::kNoOverlap, "the AOI is outside every image");
  PairSelection ranked;
  const std::vector<PairFigures> pairs = ChoosePairs(config, in.views, aoi.lonlat, &ranked);
  const auto planned = [&](const PairFigures& f) {
    const auto path = [&](int view) { return ParseImageSpec(config.images[static_cast<std::size_t>(view)]).image; };
    return PlannedPair{f, {path(f.first), path(f.second)}, PairImageDates(f, in.views)};
  };
  for (const PairFigures& f : pairs) plan->pairs.push_back(planned(f));
  for (const PairFigures& f : ranked.pairs) plan->pairs_considered.push_back(planned(f));
  return pairs;
}

// The tiles' side in pixels of the GSD: the configuration's, else what the memory budget allows.
int TilePixels(const PipelineConfig& config, int in_flight) {
  if (config.tile_size_px != 0) return config.tile_size_px;
  // The matcher needs about 3 bytes per padded disparity (128 assumed) per pixel of the crop, per job in
  // flight: the budget decides, up to 768 px (affine rectification stays within 0.02 px there), and
  // smaller while the jobs' other memory does not fit.
  const double pixels = config.memory_budget_mb * 1048576.0 / in_flight / (3.0 * 128.0);
  int tile_px = std::clamp(static_cast<int>(std::sqrt(pixels)) - 2 * config.tile_overlap_px, 128, 768);
  while (tile_px > 128 && in_flight * JobMemoryMb(config, tile_px) > config.memory_budget_mb) {
    tile_px = std::max(128, tile_px - 32);
  }
  return tile_px;
}

// The grid, and its tiles: squares of tile_px pixels of the first image's GSD, aligned to the grid,
// each matched by every pair (a job).
void PlanTiles(const RunInputs& in, const Aoi& aoi, const std::vector<PairFigures>& pairs, RunPlan* plan) {
  const PipelineConfig& config = plan->config;
  plan->gsd_m = GroundSampleDistance(in.views[0], aoi.lonlat);
  const double resolution =
      config.resolution_m > 0 ? config.resolution_m : std::max(0.1, std::round(plan->gsd_m * 10) / 10);
  plan->grid = MakeFusionGrid(aoi.crs, aoi.map, resolution);
  // The heights' datum must cover the grid: said now, not by finish after all the work.
  if (const VerticalDatum datum{config.vertical_datum}; !datum.ellipsoidal()) (void)GeoidOnGrid(datum, plan->grid);
  const int in_flight = std::max(1, omp_get_max_threads());
  plan->tile_px = TilePixels(config, in_flight);
  CheckJobMemory(config, plan->tile_px, in_flight);
  const double cell = plan->grid.resolution_m;
  plan->tile_m = std::max(cell, std::round(plan->tile_px * plan->gsd_m / cell) * cell);
  const MapBounds b = plan->grid.Bounds();
  const int nx = std::max(1, static_cast<int>(std::ceil((b.max_e - b.min_e) / plan->tile_m - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil((b.max_n - b.min_n) / plan->tile_m - 1e-9)));
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      plan->tiles.push_back({b.min_e + i * plan->tile_m, std::max(b.min_n, b.max_n - (j + 1) * plan->tile_m),
                             std::min(b.max_e, b.min_e + (i + 1) * plan->tile_m), b.max_n - j * plan->tile_m});
    }
  }
  // Several tiles: each measures its own heights with SIFT (tighter disparity ranges), within the run's.
  if (plan->tiles.size() > 1) plan->jobs_use_run_heights = false;
  for (std::size_t ti = 0; ti < plan->tiles.size(); ++ti) {
    for (std::size_t pi = 0; pi < pairs.size(); ++pi) {
      PlannedJob job;
      job.id = static_cast<int>(plan->jobs.size());
      char name[64];
      std::snprintf(name, sizeof(name), "t%03zu_p%02zu", ti, pi);
      job.name = name;
      job.tile = static_cast<int>(ti);
      job.pair = static_cast<int>(pi);
      job.first = pairs[pi].first;
      job.second = pairs[pi].second;
      job.core_map = plan->tiles[ti];
      plan->jobs.push_back(job);
    }
  }
}

PlanSummary SummaryOf(const RunPlan& plan) {
  PlanSummary s;
  s.jobs = static_cast<int>(plan.jobs.size());
  s.tiles = static_cast<int>(plan.tiles.size());
  s.pairs = static_cast<int>(plan.pairs.size());
  s.fusion_tiles = static_cast<int>(plan.fusion_tiles.size());
  for (const PlannedJob& j : plan.jobs) {
    s.jobs_on_rpc += j.triangulate_on_rpc;
    if (std::isfinite(j.camera_fit_max_px)) s.camera_fit_max_px = std::max(s.camera_fit_max_px, j.camera_fit_max_px);
  }
  return s;
}

}  // namespace

RunPlan MakePlan(const PipelineConfig& config_in, const Progress& progress, PlanSummary* summary_out) {
  const auto start = Clock::now();
  std::string why;
  if (!config_in.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "configuration: " + why);
  UseThreads(config_in.threads);
  RunPlan plan;
  plan.created = {LibraryVersion(), Invocation(), UtcTimeNow()};
  plan.config = config_in;
  Normalize(&plan.config);
  const PipelineConfig& config = plan.config;

  auto t = Clock::now();
  const RunInputs in = internal::LoadRunInputs(config);
  plan.input_fingerprints = internal::ViewFingerprints(config, in);
  CheckPixelTypes(config, in);
  std::array<double, 2> heights = FirstHeights(config, in);
  Aoi aoi = ResolveAoi(config, in.views, heights[0], heights[1]);
  plan.seconds["views"] = SecondsSince(t);
  progress.Report(0.01, "plan: views");

  plan.height_source = config.height_range ? "given"
                       : in.dem            ? "DEM " + config.dem
                                           : "the RPCs' height offsets +- 100 m";
  if (!config.height_range && !in.dem) {
    t = Clock::now();
    HeightsFromSift(config, in, &aoi, &heights, &plan);
    plan.seconds["heights"] = SecondsSince(t);
  }
  plan.min_h = heights[0];
  plan.max_h = heights[1];
  plan.aoi_map = {aoi.map.min_e, aoi.map.min_n, aoi.map.max_e, aoi.map.max_n};
  plan.aoi_lonlat = {aoi.lonlat.min_lon_deg, aoi.lonlat.min_lat_deg, aoi.lonlat.max_lon_deg, aoi.lonlat.max_lat_deg};
  progress.Report(0.02, "plan: heights");

  t = Clock::now();
  const std::vector<PairFigures> pairs = PlanPairs(in, aoi, &plan);
  plan.seconds["pairs"] = SecondsSince(t);

  t = Clock::now();
  PlanTiles(in, aoi, pairs, &plan);
  CertifyJobs(in, &plan);
  PlanFusionTiles(&plan);
  plan.seconds["tiling"] = SecondsSince(t);
  plan.seconds["plan"] = SecondsSince(start);
  plan.peak_rss_mb = internal::PeakRssMb();
  if (summary_out) {
    *summary_out = SummaryOf(plan);
    summary_out->seconds = SecondsSince(start);
  }
  plan.FreezeKeys();
  progress.Report(0.03, "plan: done");
  return plan;
}

}  // namespace satstereo
