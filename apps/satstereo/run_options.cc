#include "run_options.h"

#include <atomic>
#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>

#include "satstereo/core/error.h"
#include "satstereo/core/log.h"
#include "satstereo/io/json_file.h"
#include "satstereo/pipeline/pipeline_config_json.h"
#include "satstereo/pipeline/s2p_config.h"
#include "satstereo/pipeline/threads.h"

namespace satstereo::cli {

namespace {

std::atomic<int> interrupted{0};  // the signal that asked the stop; 0: none

void OnInterrupt(int signal) { interrupted = signal; }

int ReportUnlessInterrupted(double fraction, const char* message, void* user) {
  if (interrupted != 0) return 0;
  return StderrProgress(fraction, message, user);
}

}  // namespace

void RunConfigOptions::Register(CLI::App* c) {
  c->add_option("images", images_, "Images (NITF, GeoTIFF, any GDAL raster) as IMAGE or IMAGE:RPCFILE");
  auto* out = c->add_option("--out", out_, "Output folder (the run folder; with --s2p-config, default: its out_dir)");
  auto* aoi =
      c->add_option("--aoi", aoi_, "LON_MIN LAT_MIN LON_MAX LAT_MAX (default: the ground two images or more see)")
          ->expected(4);
  auto* aoi_map = c->add_option("--aoi-utm", aoi_map_, "E_MIN N_MIN E_MAX N_MAX in --epsg's CRS")->expected(4);
  auto* roi = c->add_option("--roi", roi_,
                            "X Y W H in pixels of the first image (as s2p's roi): the ground it sees between the "
                            "scene's heights")
                  ->expected(4);
  aoi->excludes(aoi_map);
  roi->excludes(aoi)->excludes(aoi_map);
  out_given_option_ = out;
  c->add_option("--epsg", epsg_,
                "Output CRS: any projected EPSG CRS in metres (UTM 326zz / 327zz, Lambert-93 2154, ...; default: the "
                "UTM zone of the AOI's centre)");
  c->add_option("--resolution", resolution_, "Grid resolution in metres (default: the first image's GSD, to 0.1 m)")
      ->check(kPositiveFinite);
  c->add_option(
       "--labels", labels_,
       "One label image per image (UInt8, US3D codes): fused labels; building points that the other views see as "
       "something else are dropped, ground points above the terrain too, and each cell's height comes from its "
       "label's points (a crown's from their 0.8 quantile)")
      ->expected(1, -1);
  c->add_option("--max-pairs", max_pairs_, "Keep the best N pairs (default: all accepted)")
      ->check(WholeNumberAtLeast(1));
  auto* heights = c->add_option("--height-range", heights_, "HMIN HMAX, ellipsoidal metres")->expected(2);
  auto* dem = c->add_option("--dem", dem_, "DEM for the height range of each tile (e.g. SRTM)")->check(kInputFile);
  heights->excludes(dem);
  c->add_option("--geoid", geoid_, "Geoid grid the DEM's heights are above (e.g. EGM96)")->check(kInputFile);
  c->add_option("--vertical-datum", vertical_datum_,
                "Heights written: ellipsoid (WGS 84, the default), egm96 (orthometric above PROJ's egm96_15.gtx, "
                "CRS EPSG:<epsg>+5773) or GRID, a geoid grid PROJ reads");
  auto* config =
      c->add_option("--config", config_file_, "Configuration JSON (README: every key); options here override it")
          ->check(kInputFile);
  c->add_option("--s2p-config", s2p_config_file_,
                "s2p's config.json (images, roi, dsm_resolution, out_dir, tile_size as a hint; s2p's own tuning "
                "keys are listed and ignored); options here override it")
      ->check(kInputFile)
      ->excludes(config);
  c->add_option("--threads", threads_, "Threads (OpenMP and OpenCV; default and 0: all)")->check(kThreadCount);
  c->add_flag("--label-prior", prior_,
              "Let the labels steer matching too (each census counts only neighbours of the same label; "
              "by default the labels act in fusion only)");
  c->add_flag("--fill-holes", fill_holes_,
              "Fill enclosed holes with their lowest surroundings (fusion.fill_holes; flagged in filled.tif)");
  c->add_flag("--diagnostics", diagnostics_,
              "Each job also writes what became of each pixel it matched (fate.tif), its disparity and its "
              "rectification, for `satstereo eval losses` (the config's diagnostics)");
}

PipelineConfig RunConfigOptions::Config() {
  PipelineConfig config;
  if (!config_file_.empty()) {
    const nlohmann::json json = ReadJsonFile(config_file_);
    if (LooksLikeS2pConfig(json)) {
      throw Error(ErrorCategory::kInvalidInput,
                  config_file_ +
                      ": this is s2p's configuration format (images as {\"img\": ...}): run it with "
                      "--s2p-config " +
                      config_file_);
    }
    config = PipelineConfigFromJson(json, config_file_);
  }
  if (!s2p_config_file_.empty()) {
    S2pConfig s2p = ReadS2pConfigFile(s2p_config_file_);
    if (!s2p.ignored.empty()) {
      std::string keys;
      for (const std::string& k : s2p.ignored) keys += (keys.empty() ? "" : ", ") + k;
      LogInfo(s2p_config_file_ + ": s2p's own settings, not used by satstereo: " + keys);
    }
    config = std::move(s2p.config);
    if (out_given_option_->count() == 0) out_ = s2p.out_dir;
  }
  if (out_given_option_->count() == 0 && out_.empty()) {
    // A usage error (exit 2), as a missing required option; it can only be told once the s2p
    // configuration (whose out_dir stands for --out) is read.
    throw CLI::RequiredError("--out (or an s2p configuration's out_dir)");
  }
  if (!images_.empty()) config.images = images_;
  if (!labels_.empty()) config.labels = labels_;
  // A region given as a flag replaces the file's, whatever its form.
  if (aoi_.size() == 4 || aoi_map_.size() == 4 || roi_.size() == 4) {
    config.aoi_lonlat.reset();
    config.aoi_map.reset();
    config.roi_px.reset();
  }
  if (aoi_.size() == 4) config.aoi_lonlat = std::array<double, 4>{aoi_[0], aoi_[1], aoi_[2], aoi_[3]};
  if (aoi_map_.size() == 4) config.aoi_map = std::array<double, 4>{aoi_map_[0], aoi_map_[1], aoi_map_[2], aoi_map_[3]};
  if (roi_.size() == 4) config.roi_px = std::array<double, 4>{roi_[0], roi_[1], roi_[2], roi_[3]};
  if (epsg_) config.epsg = epsg_;
  if (resolution_ > 0) config.resolution_m = resolution_;
  if (max_pairs_ >= 0) config.selection.max_pairs = max_pairs_;
  if (heights_.size() == 2) config.height_range = std::array<double, 2>{heights_[0], heights_[1]};
  if (!dem_.empty()) config.dem = dem_;
  if (!geoid_.empty()) config.geoid = geoid_;
  if (!vertical_datum_.empty()) config.vertical_datum = vertical_datum_;
  if (threads_ > 0) config.threads = threads_;
  if (prior_) config.matching.use_labels = true;
  if (fill_holes_) config.fusion.fill_holes = true;
  if (diagnostics_) config.diagnostics = true;
  std::string why;
  if (!config.Check(&why)) throw Error(ErrorCategory::kInvalidInput, why);
  return config;
}

InterruptibleProgress::InterruptibleProgress(bool quiet) {
  line_.quiet = quiet;
  interrupted = 0;
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
}

InterruptibleProgress::~InterruptibleProgress() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

int InterruptingSignal() { return interrupted.load(); }

satstereo::Progress InterruptibleProgress::progress() { return satstereo::Progress(&ReportUnlessInterrupted, &line_); }

void AddThreadsOption(CLI::App* command, int* threads) {
  command->add_option("--threads", *threads, "Threads (OpenMP and OpenCV; default: the plan's; 0: all)")
      ->check(kThreadCount);
}

}  // namespace satstereo::cli
