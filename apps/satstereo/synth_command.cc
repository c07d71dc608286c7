// satstereo synth --out DIR [--preset tiny|small|us3d|city] [--views N] [--seed S] [--pointing-error PX]

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.h"
#include "command.h"
#include "run_options.h"
#include "satstereo/core/progress.h"
#include "satstereo/pipeline/threads.h"
#include "satstereo/synth/dataset.h"

namespace satstereo::cli {

namespace {

class SynthCommand : public Command {
 public:
  CLI::App* Register(CLI::App* app) override {
    CLI::App* c = app->add_subcommand(
        "synth", "Generate a synthetic city with multi-date satellite views (NITF + RPC) and exact ground truth");
    c->add_option("--out", out_, "Output folder (created if missing; new or empty unless --overwrite)")->required();
    c->add_flag("--overwrite", options_.overwrite, "Write into a folder that holds files (an earlier city's)");
    c->add_option(
         "--preset", options_.preset,
         "tiny (seconds, for tests), small (the demo), us3d (2048 px tiles), city (2 km, 12 views: city-scale runs)")
        ->check(CLI::IsMember({"tiny", "small", "us3d", "city"}))
        ->capture_default_str();
    c->add_option("--views", options_.views, "Number of views (default: the preset's)")->check(CLI::Range(2, 64));
    c->add_option("--seed", options_.seed, "Random seed: the same seed gives the same bytes")->capture_default_str();
    c->add_option("--pointing-error", options_.pointing_error_px,
                  "Bias of each view's RPC, in pixels, in a random direction (exercises pointing correction)")
        ->check(CLI::Range(0.0, 50.0));
    c->add_option("--threads", threads_, "Threads (default and 0: all; the output does not depend on it)")
        ->check(kThreadCount);
    AddCommonOptions(c, &common_);
    return c;
  }

  void Run() override {
    InstallStderrLog(common_.quiet);
    UseThreads(threads_);
    ProgressLine line;
    line.quiet = common_.quiet || common_.json;
    const SynthSummary summary = GenerateDataset(options_, out_, Progress(&StderrProgress, &line));
    if (common_.json) {
      nlohmann::json views = nlohmann::json::array();
      for (const SynthView& v : summary.views) {
        views.push_back({{"name", v.name},
                         {"image", v.image},
                         {"datetime", v.time.ToIso8601()},
                         {"incidence_deg", v.incidence_deg},
                         {"rpc_fit_max_px", v.rpc_max_px}});
      }
      std::cout << nlohmann::json{{"manifest", summary.manifest},
                                  {"seconds", summary.seconds},
                                  {"grid", {summary.grid_width, summary.grid_height}},
                                  {"views", views}}
                       .dump(2)
                << "\n";
      return;
    }
    std::printf("%s: %zu views over a %d x %d grid in %.1f s\n", summary.manifest.c_str(), summary.views.size(),
                summary.grid_width, summary.grid_height, summary.seconds);
    for (const SynthView& v : summary.views) {
      std::printf("  %s  %s  %4d x %4d px  incidence %4.1f deg  sun el %4.1f az %5.1f  RPC max %.2g px\n",
                  v.name.c_str(), v.time.ToIso8601().c_str(), v.width, v.height, v.incidence_deg, v.sun.elevation_deg,
                  v.sun.azimuth_deg, v.rpc_max_px);
    }
  }

 private:
  SynthOptions options_;
  std::string out_;
  int threads_ = 0;
  CommonOptions common_;
};

}  // namespace

std::unique_ptr<Command> MakeSynthCommand() { return std::make_unique<SynthCommand>(); }

}  // namespace satstereo::cli
