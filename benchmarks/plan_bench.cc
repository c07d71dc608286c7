// Planning at city scale, simulated: a 10 x 10 km AOI (100 km2) seen by 30 WorldView-3-like
// multi-date views (0.31 m GSD, 5 - 30 degrees off nadir, over two years), known from their RPCs
// alone: each view is a VRT of its size and RPC, no pixel exists. satstereo plans it with the
// heights given (as a DEM would), 0.5 m cells and the 40 best pairs: jobs, fusion tiles, the plan's
// time and its file size. No pixel is read: planning needs none when the heights are given.
// Run: build/benchmarks/plan_bench; figures in benchmarks/README.md.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "satstereo/geo/local_enu_frame.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/pipeline/plan.h"
#include "satstereo/rpc/rpc_from_camera.h"
#include "satstereo/synth/pushbroom_camera.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

constexpr double kLon = -81.66, kLat = 30.33;  // Jacksonville, a US3D city
constexpr double kAoiM = 10000, kGsdM = 0.31;

// Writes `count` views as VRTs into `dir`; returns their paths.
std::vector<std::string> WriteViews(const std::string& dir, int count) {
  fs::create_directories(dir);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const LocalEnuFrame frame({kLon, kLat, 0.0});
  const double margin = 400;  // the parallax of 100 m of relief at 30 degrees, and more
  GroundVolume volume;
  const GeodeticPoint sw = frame.ToGeodetic({-0.5 * kAoiM - margin, -0.5 * kAoiM - margin, 0.0});
  const GeodeticPoint ne = frame.ToGeodetic({0.5 * kAoiM + margin, 0.5 * kAoiM + margin, 0.0});
  volume = {sw.lon_deg, ne.lon_deg, sw.lat_deg, ne.lat_deg, -50.0, 150.0};
  std::vector<std::string> paths;
  for (int v = 0; v < count; ++v) {
    PushbroomCamera camera = SatelliteCamera(5 + 25 * u(rng), 360 * u(rng), 188 + 12 * (u(rng) - 0.5), kGsdM);
    int width = 0, height = 0;
    FrameSquare(kAoiM + 2 * margin, &camera, &width, &height);
    const GeodeticPushbroom geodetic{&camera, &frame, 0.0, 0.0};
    const RpcModel rpc = FitRpcToCamera(geodetic, volume);
    // A date over two years, near 10:30 local solar time.
    const int day = static_cast<int>(730 * u(rng));
    char date[32];
    std::snprintf(date, sizeof(date), "%04d%02d%02d1600%02d", 2018 + day / 365, 1 + (day % 365) / 31,
                  1 + (day % 365) % 28, static_cast<int>(60 * u(rng)));
    const std::string path = dir + "/view_" + std::to_string(v) + ".vrt";
    std::ofstream out(path);
    out << "<VRTDataset rasterXSize=\"" << width << "\" rasterYSize=\"" << height << "\">\n";
    out << "  <Metadata domain=\"RPC\">\n";
    for (const auto& [key, value] : RpcToGdalMetadata(rpc))
      out << "    <MDI key=\"" << key << "\">" << value << "</MDI>\n";
    out << "  </Metadata>\n  <Metadata><MDI key=\"NITF_IDATIM\">" << date << "</MDI></Metadata>\n";
    out << "  <VRTRasterBand dataType=\"UInt16\" band=\"1\"/>\n</VRTDataset>\n";
    paths.push_back(path);
  }
  return paths;
}

void BM_PlanCity(benchmark::State& state) {
  const int views = static_cast<int>(state.range(0)), max_pairs = static_cast<int>(state.range(1));
  const std::string dir = (fs::temp_directory_path() / "satstereo_plan_bench").string();
  PipelineConfig config;
  config.images = WriteViews(dir, views);
  const LocalEnuFrame frame({kLon, kLat, 0.0});
  const GeodeticPoint sw = frame.ToGeodetic({-0.5 * kAoiM, -0.5 * kAoiM, 0.0});
  const GeodeticPoint ne = frame.ToGeodetic({0.5 * kAoiM, 0.5 * kAoiM, 0.0});
  config.aoi_lonlat = std::array<double, 4>{sw.lon_deg, sw.lat_deg, ne.lon_deg, ne.lat_deg};
  config.height_range = std::array<double, 2>{-10.0, 90.0};
  config.resolution_m = 0.5;
  config.selection.max_pairs = max_pairs;
  RunPlan plan;
  for (auto _ : state) {
    plan = MakePlan(config);
    WritePlanFile(plan, dir + "/plan.json");
  }
  int on_rpc = 0;
  double worst = 0;
  for (const PlannedJob& j : plan.jobs) {
    on_rpc += j.triangulate_on_rpc;
    if (std::isfinite(j.camera_fit_max_px)) worst = std::max(worst, j.camera_fit_max_px);
  }
  state.counters["jobs"] = static_cast<double>(plan.jobs.size());
  state.counters["tiles"] = static_cast<double>(plan.tiles.size());
  state.counters["pairs"] = static_cast<double>(plan.pairs.size());
  state.counters["fusion_tiles"] = static_cast<double>(plan.fusion_tiles.size());
  state.counters["plan_MB"] = static_cast<double>(fs::file_size(dir + "/plan.json")) / 1048576.0;
  state.counters["jobs_on_rpc"] = on_rpc;
  state.counters["fit_max_px"] = worst;
  state.counters["tile_m"] = plan.tile_m;
  state.SetLabel(plan.camera_certification);
  fs::remove_all(dir);
}
BENCHMARK(BM_PlanCity)->Args({30, 40})->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace satstereo

BENCHMARK_MAIN();
