// satstereo synth --out DIR [--preset tiny|small|us3d|city] [--views N] [--seed S] [--pointing-error PX]

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.h"
#include "command.h"
#include "option_flags.h"
#include "run_options.h"
#include "satstereo/core/progress.h"
#include "satstereo/io/options_json.h"
#include "satstereo/pipeline/threads.h"
#include "satstereo/synth/dataset.h"

namespace satstereo::cli {

namespace {

class SynthCommand : public LeafCommand {
 public:
  SynthCommand()
      : LeafCommand("synth",
                    "Generate a synthetic city with multi-date satellite views (NITF + RPC) and exact ground truth") {}

  void AddOptions(CLI::App* c) override {
    c->add_option("--out", out_, "Output folder (created if missing; new or empty unless --overwrite)")->required();
    AddOptionFlags(c, &options_, "");
    c->get_option("--preset")->check(CLI::IsMember({"tiny", "small", "us3d", "city"}));
    c->add_option("--threads", threads_, "Threads (default and 0: all; the output does not depend on it)")
        ->check(kThreadCount);
  }

  void Execute() override {
    UseThreads(threads_);
    ProgressLine line;
    line.quiet = common_.quiet || common_.json;
    const SynthSummary summary = GenerateDataset(options_, out_, Progress(&StderrProgress, &line));
    if (common_.json) {
      std::cout << RecordToJson(summary).dump(2) << "\n";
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
};

}  // namespace

std::unique_ptr<Command> MakeSynthCommand() { return std::make_unique<SynthCommand>(); }

}  // namespace satstereo::cli
