// satstereo dsm IMAGE... --out DIR [--aoi LON_MIN LAT_MIN LON_MAX LAT_MAX | --aoi-utm E_MIN N_MIN E_MAX N_MAX --epsg C]
//               [--resolution M] [--labels LABELS...] [--max-pairs N] [--height-range HMIN HMAX | --dem DEM [--geoid
//               G]]
//               [--config FILE.json] [--threads N] [--label-prior] [--resume | --overwrite] [--json]

#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.h"
#include "command.h"
#include "run_options.h"
#include "satstereo/pipeline/pipeline.h"

namespace satstereo::cli {

namespace {

class DsmCommand : public LeafCommand {
 public:
  DsmCommand()
      : LeafCommand("dsm", "End to end: images with RPCs -> DSM and label map on a map grid (UTM or --epsg)") {}

  void AddOptions(CLI::App* c) override {
    run_.Register(c);
    auto* resume = c->add_flag("--resume", resume_, "Reuse the finished jobs of an earlier run in --out");
    auto* overwrite = c->add_flag("--overwrite", overwrite_, "Start over in an existing --out");
    resume->excludes(overwrite);
    c->footer(std::string(kRunOutputsHelp) + " The same as\n" +
              "`satstereo plan`, `run`, `fuse` and `finish` one after the other.\n"
              "Ctrl-C or SIGTERM stops cleanly; --resume then reuses the finished jobs.");
  }

  void Execute() override {
    const PipelineConfig config = run_.Config();
    InterruptibleProgress interrupt(common_.quiet);
    PipelineRunOptions options;
    options.resume = resume_;
    options.overwrite = overwrite_;
    options.progress = interrupt.progress();
    const PipelineSummary s = RunPipeline(config, run_.out(), options);
    if (common_.json) {
      std::ifstream in(s.report);
      std::cout << nlohmann::json::parse(in).dump(2) << "\n";
      return;
    }
    std::printf("%s\n", run_.out().c_str());
    std::printf("  jobs         %d (tiles x pairs): %d done (%d reused), %d failed, %d outside\n", s.jobs, s.done,
                s.reused, s.failed, s.outside);
    std::printf("  points       %lld, grid completeness %.1f %%\n", static_cast<long long>(s.points),
                100 * s.completeness);
    std::printf("  time         %.1f s; report %s\n", s.seconds, s.report.c_str());
  }

 private:
  RunConfigOptions run_;
  bool resume_ = false, overwrite_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeDsmCommand() { return std::make_unique<DsmCommand>(); }

}  // namespace satstereo::cli
