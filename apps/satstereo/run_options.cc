#include "run_options.h"

#include <atomic>
#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>

#include "satstereo/core/error.h"
#include "satstereo/core/log.h"
#include "satstereo/io/json_file.h"
#include "satstereo/io/options_json.h"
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
  c->add_option("images", flags_.images, "Images (NITF, GeoTIFF, any GDAL raster) as IMAGE or IMAGE:RPCFILE");
  auto* out = c->add_option("--out", out_, "Output folder (the run folder; with --s2p-config, default: its out_dir)");
  out_given_option_ = out;
  auto* config =
      c->add_option("--config", config_file_, "Configuration JSON (README: every key); the flags here override it")
          ->check(kInputFile);
  c->add_option("--s2p-config", s2p_config_file_,
                "s2p's config.json (images, roi, dsm_resolution, out_dir, tile_size as a hint; s2p's own tuning "
                "keys are listed and ignored); the flags here override it")
      ->check(kInputFile)
      ->excludes(config);
  // Every key of the configuration is a flag (README: the table of keys); the images are the
  // positional arguments, the pairs a list of lists only a file holds.
  flags_.images.clear();
  AddFieldFlags(
      c, &flags_, [](const std::string& key) { return key != "images" && key != "pairs"; }, "", &given_);
  flag_images_ = c->get_option("images");
  c->get_option("--aoi-lonlat")->excludes("--aoi-map")->excludes("--roi-px");
  c->get_option("--aoi-map")->excludes("--roi-px");
  c->get_option("--height-range")->excludes("--dem");
  c->get_option("--dem")->check(kInputFile);
  c->get_option("--geoid")->check(kInputFile);
  c->get_option("--labels")->expected(1, -1);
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
  if (flag_images_->count() > 0) config.images = flags_.images;
  // A region given as a flag replaces the file's, whatever its form.
  const nlohmann::json given = GivenFields(PipelineConfigToJson(flags_), given_);
  if (given.contains("aoi_lonlat") || given.contains("aoi_map") || given.contains("roi_px")) {
    config.aoi_lonlat.reset();
    config.aoi_map.reset();
    config.roi_px.reset();
  }
  ReadOptionsJson(given, &config, "", "the command line");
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

}  // namespace satstereo::cli
