// RPC throughput: satstereo's batch projection and localization against GDAL's RPC transformer on the
// same points in the same binary (1 and 2 threads), and the 3x4 fit of a 2048 x 2048 window.
//
//   build/benchmarks/rpc_bench                      all of it
//   build/benchmarks/rpc_bench --benchmark_filter=Project
//
// The per-point geodesy of triangulation: a job's ENU points to UTM and ellipsoidal height, by the
// exact chain (LocalEnuFrame::ToGeodetic, GeodeticToUtm) and by the job's LocalMapProjection, one thread.
//
// items_per_second is points/s over all threads. GDAL's transformer is one call per thread on that
// thread's share of the points, one transformer per thread.

#include <benchmark/benchmark.h>
#include <cpl_string.h>
#include <gdal.h>
#include <gdal_alg.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "bench_support.h"
#include "satstereo/geo/local_enu_frame.h"
#include "satstereo/geo/local_map_projection.h"
#include "satstereo/geo/utm.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rpc/projection_fit.h"
#include "satstereo/rpc/rpc_kernels.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {
namespace {

constexpr const char* kImage = "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF";
constexpr std::size_t kPoints = std::size_t{1} << 18;

struct Fixture {
  bool ok = false;
  std::string error;
  RpcModel rpc;
  std::map<std::string, std::string> items;
  // Ground points uniform in the validity volume, and pixels uniform over the image at random heights.
  std::vector<double> lon, lat, h;
  std::vector<double> col, row, hp;
};

const Fixture& GetFixture() {
  static const Fixture fixture = [] {
    Fixture f;
    const std::string path = bench::DataPath(kImage);
    if (path.empty()) {
      f.error = std::string("../shared/data/") + kImage + " not found (set SATSTEREO_DATA_DIR)";
      return f;
    }
    f.rpc = ReadImageRpc(path);
    f.items = RpcToGdalMetadata(f.rpc);
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (std::size_t i = 0; i < kPoints; ++i) {
      f.lon.push_back(f.rpc.lon_off + 0.9 * unit(random) * f.rpc.lon_scale);
      f.lat.push_back(f.rpc.lat_off + 0.9 * unit(random) * f.rpc.lat_scale);
      f.h.push_back(f.rpc.height_off + 0.9 * unit(random) * f.rpc.height_scale);
      f.col.push_back(f.rpc.samp_off + 0.9 * unit(random) * f.rpc.samp_scale);
      f.row.push_back(f.rpc.line_off + 0.9 * unit(random) * f.rpc.line_scale);
      f.hp.push_back(f.rpc.height_off + 0.9 * unit(random) * f.rpc.height_scale);
    }
    f.ok = true;
    return f;
  }();
  return fixture;
}

// One GDAL RPC transformer (no DEM) built from the same RPC items.
class GdalTransformer {
 public:
  explicit GdalTransformer(const std::map<std::string, std::string>& items) {
    CPLStringList md;
    for (const auto& [k, v] : items) md.SetNameValue(k.c_str(), v.c_str());
    GDALRPCInfoV2 info;
    if (GDALExtractRPCInfoV2(md.List(), &info)) handle_ = GDALCreateRPCTransformerV2(&info, FALSE, 0.0, nullptr);
  }
  ~GdalTransformer() {
    if (handle_ != nullptr) GDALDestroyRPCTransformer(handle_);
  }
  GdalTransformer(const GdalTransformer&) = delete;
  GdalTransformer& operator=(const GdalTransformer&) = delete;
  // ground_to_pixel: lon/lat/h in x/y/z -> GDAL pixels; otherwise pixels at height z -> lon/lat.
  int Transform(bool ground_to_pixel, int n, double* x, double* y, double* z, int* ok) const {
    GDALRPCTransform(handle_, ground_to_pixel ? TRUE : FALSE, n, x, y, z, ok);
    return static_cast<int>(std::count(ok, ok + n, 0));
  }
  bool valid() const { return handle_ != nullptr; }

 private:
  void* handle_ = nullptr;
};

bool SetUp(benchmark::State& state, const Fixture& f) {
  if (!f.ok) {
    state.SkipWithError(f.error.c_str());
    return false;
  }
  omp_set_num_threads(static_cast<int>(state.range(0)));
  return true;
}

void BM_SatstereoProjectBatch(benchmark::State& state) {
  const Fixture& f = GetFixture();
  if (!SetUp(state, f)) return;
  std::vector<double> col(kPoints), row(kPoints);
  for (auto _ : state) {
    f.rpc.ProjectBatch(f.lon, f.lat, f.h, col, row);
    benchmark::DoNotOptimize(col.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kPoints));
}

void BM_SatstereoLocalizeBatch(benchmark::State& state) {
  const Fixture& f = GetFixture();
  if (!SetUp(state, f)) return;
  std::vector<double> lon(kPoints), lat(kPoints);
  std::size_t failures = 0;
  for (auto _ : state) {
    failures = f.rpc.LocalizeBatch(f.col, f.row, f.hp, lon, lat);
    benchmark::DoNotOptimize(lon.data());
    benchmark::ClobberMemory();
  }
  if (failures != 0) state.SkipWithError("localization did not converge everywhere");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kPoints));
}

// GDAL on the same points: each thread transforms its contiguous share with its own transformer.
void RunGdal(benchmark::State& state, bool ground_to_pixel) {
  const Fixture& f = GetFixture();
  if (!SetUp(state, f)) return;
  const int threads = static_cast<int>(state.range(0));
  std::vector<std::unique_ptr<GdalTransformer>> transformers;
  for (int t = 0; t < threads; ++t) transformers.push_back(std::make_unique<GdalTransformer>(f.items));
  if (!transformers[0]->valid()) {
    state.SkipWithError("GDAL cannot build the RPC transformer");
    return;
  }
  const auto& in_x = ground_to_pixel ? f.lon : f.col;
  const auto& in_y = ground_to_pixel ? f.lat : f.row;
  const auto& in_z = ground_to_pixel ? f.h : f.hp;
  std::vector<double> x(kPoints), y(kPoints), z(kPoints);
  std::vector<int> ok(kPoints);
  int failures = 0;
  for (auto _ : state) {
    state.PauseTiming();  // GDAL transforms in place: restore the inputs outside the timed region
    std::copy(in_x.begin(), in_x.end(), x.begin());
    std::copy(in_y.begin(), in_y.end(), y.begin());
    std::copy(in_z.begin(), in_z.end(), z.begin());
    state.ResumeTiming();
    failures = 0;
#pragma omp parallel num_threads(threads) reduction(+ : failures)
    {
      const int t = omp_get_thread_num();
      const std::size_t begin = kPoints * t / threads, end = kPoints * (t + 1) / threads;
      const int n = static_cast<int>(end - begin);
      failures += transformers[t]->Transform(ground_to_pixel, n, &x[begin], &y[begin], &z[begin], &ok[begin]);
    }
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  state.counters["failures"] = failures;
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kPoints));
}

void BM_GdalProject(benchmark::State& state) { RunGdal(state, true); }
void BM_GdalLocalize(benchmark::State& state) { RunGdal(state, false); }

// Not timed: the two projections agree on these points (to 1e-6 px, GDAL's +0.5 pixel convention
// removed), so the throughputs compare the same computation. Returns the worst difference in px.
double WorstDifferenceFromGdal(const Fixture& f) {
  GdalTransformer gdal(f.items);
  std::vector<double> col(kPoints), row(kPoints);
  f.rpc.ProjectBatch(f.lon, f.lat, f.h, col, row);
  std::vector<double> x = f.lon, y = f.lat, z = f.h;
  std::vector<int> ok(kPoints);
  if (!gdal.valid() || gdal.Transform(true, static_cast<int>(kPoints), x.data(), y.data(), z.data(), ok.data()) != 0) {
    return std::numeric_limits<double>::infinity();
  }
  double worst = 0;
  for (std::size_t i = 0; i < kPoints; ++i) {
    worst =
        std::max({worst, std::abs(x[i] - kGdalRpcPixelOffset - col[i]), std::abs(y[i] - kGdalRpcPixelOffset - row[i])});
  }
  return worst;
}

void BM_FitProjection2048(benchmark::State& state) {
  const Fixture& f = GetFixture();
  if (!SetUp(state, f)) return;
  const ImageWindow window{f.rpc.samp_off - 1024, f.rpc.line_off - 1024, 2048, 2048};
  const double hmin = f.rpc.height_off - 250, hmax = f.rpc.height_off + 250;
  double rms = 0;
  for (auto _ : state) {
    const ProjectionFit fit = FitProjection(f.rpc, window, hmin, hmax);
    rms = fit.summary.rms_px;
  }
  char label[64];
  std::snprintf(label, sizeof(label), "fit RMS %.3f px", rms);
  state.SetLabel(label);
}

// Points of a 3 km x 3 km x 1.6 km job box around a ZY-3-like origin.
struct GeodesyCase {
  LocalEnuFrame frame{GeodeticPoint{-135.0, 30.0, 500.0}};
  UtmZone zone = UtmZoneOf(-135.0, 30.0);
  std::vector<EnuPoint> points;
  GeodesyCase() {
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> horizontal(-1500, 1500), vertical(-800, 800);
    points.resize(1 << 18);
    for (EnuPoint& p : points) p = {horizontal(rng), horizontal(rng), vertical(rng)};
  }
};

void BM_GeodesyExact(benchmark::State& state) {
  static const GeodesyCase c;
  double sum = 0;
  for (auto _ : state) {
    for (const EnuPoint& p : c.points) {
      const GeodeticPoint g = c.frame.ToGeodetic(p);
      const MapPoint u = GeodeticToUtm(g.lon_deg, g.lat_deg, c.zone);
      sum += u.easting_m + u.northing_m + g.h_m;
    }
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * c.points.size()));
}

void BM_GeodesyLocalMapProjection(benchmark::State& state) {
  static const GeodesyCase c;
  const LocalMapProjection map(c.frame, c.zone, {-1500, -1500, -800}, {1500, 1500, 800});
  double sum = 0;
  for (auto _ : state) {
    for (const EnuPoint& p : c.points) {
      double e = 0, n = 0, h = 0;
      map.Map(p, &e, &n, &h);
      sum += e + n + h;
    }
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * c.points.size()));
  char label[64];
  std::snprintf(label, sizeof(label), "check grid within %.1g m", map.max_error_m());
  state.SetLabel(label);
}

BENCHMARK(BM_SatstereoProjectBatch)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GdalProject)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SatstereoLocalizeBatch)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GdalLocalize)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitProjection2048)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeodesyExact)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeodesyLocalMapProjection)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace satstereo

int main(int argc, char** argv) {
  GDALAllRegister();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const satstereo::Fixture& f = satstereo::GetFixture();
  if (!f.ok) {
    std::fprintf(stderr, "rpc_bench: %s\n", f.error.c_str());
    const char* ci = std::getenv("CI");
    return ci != nullptr && std::string(ci) == "true" ? 1 : 0;
  }
  const double worst = satstereo::WorstDifferenceFromGdal(f);
  std::printf("satstereo vs GDAL projection on the benchmark's %zu points: worst difference %.3g px; SIMD target %s\n",
              satstereo::kPoints, worst, satstereo::rpc_kernels::CurrentTarget().c_str());
  if (!(worst < 1e-6)) {
    std::fprintf(stderr, "rpc_bench: satstereo and GDAL disagree by more than 1e-6 px\n");
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
