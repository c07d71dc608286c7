// satstereo dsm IMAGE... --out DIR [--aoi LON_MIN LAT_MIN LON_MAX LAT_MAX | --aoi-utm E_MIN N_MIN E_MAX N_MAX --epsg C]
//               [--resolution M] [--labels LABELS...] [--max-pairs N] [--height-range HMIN HMAX | --dem DEM [--geoid
//               G]]
//               [--config FILE.json] [--threads N] [--label-prior] [--resume | --overwrite] [--json]

#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "cli_support.h"
#include "command.h"
#include "satstereo/core/error.h"
#include "satstereo/pipeline/pipeline.h"

namespace satstereo::cli {

namespace {

std::atomic<bool> interrupted{false};

void OnInterrupt(int) { interrupted = true; }

struct ProgressState {
  ProgressLine line;
};

int Progress(double fraction, const char* message, void* user) {
  if (interrupted) return 0;
  return StderrProgress(fraction, message, &static_cast<ProgressState*>(user)->line);
}

class DsmCommand : public Command {
 public:
  CLI::App* Register(CLI::App* app) override {
    CLI::App* c = app->add_subcommand("dsm", "End to end: images with RPCs -> DSM and label map on a UTM grid");
    c->add_option("images", images_, "Images (NITF, GeoTIFF, any GDAL raster) as IMAGE or IMAGE:RPCFILE");
    c->add_option("--out", out_, "Output folder")->required();
    auto* aoi =
        c->add_option("--aoi", aoi_, "LON_MIN LAT_MIN LON_MAX LAT_MAX (default: the ground two images or more see)")
            ->expected(4);
    auto* aoi_utm = c->add_option("--aoi-utm", aoi_utm_, "E_MIN N_MIN E_MAX N_MAX in --epsg")->expected(4);
    aoi->excludes(aoi_utm);
    c->add_option("--epsg", epsg_, "Output UTM CRS, 326zz or 327zz (default: the AOI centre's zone)");
    c->add_option("--resolution", resolution_, "Grid resolution in metres (default: the first image's GSD, to 0.1 m)");
    c->add_option(
         "--labels", labels_,
         "One label image per image (UInt8, US3D codes): fused labels; building points that the other views see as "
         "something else are dropped, ground points above the terrain too, and each cell's height comes from its "
         "label's points (a crown's from their 0.8 quantile)")
        ->expected(1, -1);
    c->add_option("--max-pairs", max_pairs_, "Keep the best N pairs (default: all accepted)");
    auto* heights = c->add_option("--height-range", heights_, "HMIN HMAX, ellipsoidal metres")->expected(2);
    auto* dem =
        c->add_option("--dem", dem_, "DEM for the height range of each tile (e.g. SRTM)")->check(CLI::ExistingFile);
    heights->excludes(dem);
    c->add_option("--geoid", geoid_, "Geoid grid the DEM's heights are above (e.g. EGM96)")->check(CLI::ExistingFile);
    c->add_option("--config", config_file_, "Configuration JSON (README: every key); options here override it")
        ->check(CLI::ExistingFile);
    c->add_option("--threads", threads_, "OpenMP threads (default: all)")->check(CLI::PositiveNumber);
    c->add_flag("--label-prior", prior_,
                "Let the labels steer matching too (each census counts only neighbours of the same label; "
                "by default the labels act in fusion only)");
    c->add_flag("--fill-holes", fill_holes_,
                "Fill enclosed holes with their lowest surroundings (fusion.fill_holes; flagged in filled.tif)");
    auto* resume = c->add_flag("--resume", resume_, "Reuse the finished tiles of an earlier run in --out");
    auto* overwrite = c->add_flag("--overwrite", overwrite_, "Start over in an existing --out");
    resume->excludes(overwrite);
    AddCommonOptions(c, &common_);
    c->footer(
        "Writes dsm.tif, labels.tif (with --labels), count.tif, spread.tif, filled.tif (with --fill-holes),\n"
        "cloud.ply, preview.png, report.json\n"
        "(seconds per stage, pairs with their figures, every tile's status, peak memory) and\n"
        "config.effective.json. Ctrl-C stops cleanly; --resume then reuses the finished tiles.");
    return c;
  }

  void Run() override {
    InstallStderrLog(common_.quiet);
    PipelineConfig config;
    if (!config_file_.empty()) {
      std::ifstream in(config_file_);
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception& e) {
        throw Error(ErrorCategory::kInvalidInput, config_file_ + ": not JSON: " + e.what());
      }
      config = PipelineConfigFromJson(j, config_file_);
    }
    if (!images_.empty()) config.images = images_;
    if (!labels_.empty()) config.labels = labels_;
    if (aoi_.size() == 4) config.aoi_lonlat = std::array<double, 4>{aoi_[0], aoi_[1], aoi_[2], aoi_[3]};
    if (aoi_utm_.size() == 4)
      config.aoi_utm = std::array<double, 4>{aoi_utm_[0], aoi_utm_[1], aoi_utm_[2], aoi_utm_[3]};
    if (epsg_) config.utm_epsg = epsg_;
    if (resolution_ > 0) config.resolution_m = resolution_;
    if (max_pairs_ >= 0) config.selection.max_pairs = max_pairs_;
    if (heights_.size() == 2) config.height_range = std::array<double, 2>{heights_[0], heights_[1]};
    if (!dem_.empty()) config.dem = dem_;
    if (!geoid_.empty()) config.geoid = geoid_;
    if (threads_ > 0) config.threads = threads_;
    if (prior_) config.matching.use_labels = true;
    if (fill_holes_) config.fusion.fill_holes = true;
    std::string why;
    if (!config.Check(&why)) throw Error(ErrorCategory::kInvalidInput, why);

    ProgressState state;
    state.line.quiet = common_.quiet;
    PipelineRunOptions options;
    options.resume = resume_;
    options.overwrite = overwrite_;
    options.progress = satstereo::Progress(&Progress, &state);
    std::signal(SIGINT, OnInterrupt);
    const PipelineSummary s = RunPipeline(config, out_, options);
    std::signal(SIGINT, SIG_DFL);
    if (common_.json) {
      std::ifstream in(s.report);
      std::cout << nlohmann::json::parse(in).dump(2) << "\n";
      return;
    }
    std::printf("%s\n", out_.c_str());
    std::printf("  jobs         %d (tiles x pairs): %d done (%d reused), %d failed, %d outside\n", s.jobs, s.done,
                s.reused, s.failed, s.outside);
    std::printf("  points       %lld, grid completeness %.1f %%\n", static_cast<long long>(s.points),
                100 * s.completeness);
    std::printf("  time         %.1f s; report %s\n", s.seconds, s.report.c_str());
  }

 private:
  std::vector<std::string> images_, labels_;
  std::vector<double> aoi_, aoi_utm_, heights_;
  std::string out_, dem_, geoid_, config_file_;
  int epsg_ = 0, max_pairs_ = -1, threads_ = 0;
  double resolution_ = 0;
  bool resume_ = false, overwrite_ = false, prior_ = false, fill_holes_ = false;
  CommonOptions common_;
};

}  // namespace

std::unique_ptr<Command> MakeDsmCommand() { return std::make_unique<DsmCommand>(); }

}  // namespace satstereo::cli
