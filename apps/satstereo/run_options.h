#pragma once

// The options `satstereo dsm` and `satstereo plan` share: everything a run's configuration holds,
// from --config and the flags that override it; and the interrupt flag of the stage commands.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "cli_support.h"
#include "option_flags.h"
#include "satstereo/core/progress.h"
#include "satstereo/pipeline/pipeline_config.h"

namespace satstereo::cli {

class RunConfigOptions {
 public:
  // Adds the images, --out and the configuration flags to `command`.
  void Register(CLI::App* command);
  // The configuration file (ours, or s2p's) merged with the flags, checked; it also settles out().
  // Throws Error(kInvalidInput), and CLI::RequiredError (a usage error) when no output folder is given.
  PipelineConfig Config();
  // After Config(): --out, else an s2p configuration's out_dir.
  const std::string& out() const { return out_; }

 private:
  PipelineConfig flags_;          // what the flags wrote
  std::vector<FieldFlag> given_;  // which fields they are
  std::string out_, config_file_, s2p_config_file_;
  CLI::Option* out_given_option_ = nullptr;
  CLI::Option* flag_images_ = nullptr;
};

// What a run writes (dsm and finish --help): every name of RunOutputNames().
inline constexpr const char* kRunOutputsHelp =
    "Writes dsm.tif (heights), count.tif (points and pairs per cell), spread.tif (their median absolute\n"
    "deviation), uncertainty.tif (the 68 % and 90 % bounds of each cell's height error), ortho.tif (the left\n"
    "images' intensities), change.tif (with a fusion change policy), filled.tif (with --fill-holes), labels.tif with\n"
    "labels.tif.aux.xml (class names) and labels.qml (QGIS's legend of the codes present) (with --labels),\n"
    "cloud.ply and cloud.las (every point), preview.png (hillshade | labels), report.json (seconds per\n"
    "stage, pairs with their figures, every job's status, peak memory) and config.effective.json,\n"
    "beside the run's plan.json, jobs/ and fused/.";

// SIGINT and SIGTERM (what batch systems send) stop a stage cleanly at the next progress report.
class InterruptibleProgress {
 public:
  explicit InterruptibleProgress(bool quiet);
  ~InterruptibleProgress();
  satstereo::Progress progress();

 private:
  ProgressLine line_;
};

// The signal (SIGINT, SIGTERM) that stopped the stage, 0 when none did.
int InterruptingSignal();

}  // namespace satstereo::cli
