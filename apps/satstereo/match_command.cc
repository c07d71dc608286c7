// satstereo match LEFT RIGHT --out DISP.tif [--method sgm|mgm|opencv-sgbm] [--disparity-range DMIN DMAX]
//                [a flag for every SgmOptions field] [--wls] ...
// Parses the options and calls MatchFiles (sgm/match_files.h).

#include <cstdio>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.h"
#include "command.h"
#include "option_flags.h"
#include "run_options.h"
#include "satstereo/core/log.h"
#include "satstereo/io/options_json.h"
#include "satstereo/pipeline/match_files.h"
#include "satstereo/pipeline/threads.h"

namespace satstereo::cli {

namespace {

class MatchCommand : public LeafCommand {
 public:
  MatchCommand()
      : LeafCommand("match",
                    "Dense disparity of a rectified pair (SGM or MGM on census and/or AD costs, WLS, semantic prior)") {
  }

  void AddOptions(CLI::App* c) override {
    c->add_option("left", q_.left_image, "Rectified left image (8- or 16-bit)")->required()->check(kInputFile);
    c->add_option("right", q_.right_image, "Rectified right image, same size")->required()->check(kInputFile);
    c->add_option("--out", q_.disparity, "Left disparity, Float32 GeoTIFF (NaN = invalid); x_right = x_left - d")
        ->required();
    c->add_option("--confidence", q_.confidence, "Confidence GeoTIFF (default: OUT with _confidence.tif)");
    c->add_option("--right-out", q_.right_disparity, "Also write the right disparity (integer, from the same costs)");
    c->add_option("--method", method_,
                  "sgm, mgm (Facciolo 2015; --paths 4 or 8 directions) or opencv-sgbm (OpenCV StereoSGBM "
                  "MODE_HH, the baseline)")
        ->check(CLI::IsMember({"sgm", "mgm", "opencv-sgbm"}));
    c->add_option("--disparity-range", range_, "DMIN DMAX, inclusive, may be negative (default -64 63)")->expected(2);
    AddOptionFlags(c, &q_.sgm, [](const char* key) {
      // The range is --disparity-range; --method also offers OpenCV's matcher.
      return std::strcmp(key, "min_disparity") != 0 && std::strcmp(key, "max_disparity") != 0 &&
             std::strcmp(key, "method") != 0;
    });
    c->get_option("--paths")->check(CLI::IsMember({4, 8, 16}));
    c->add_flag("--wls", q_.wls, "Edge-aware WLS filtering (OpenCV ximgproc) of the disparity");
    AddOptionFlags(c, &q_.wls_options, "wls-");
    c->add_option("--labels", q_.left_labels,
                  "Left semantic labels (US3D codes, 8-bit): water invalid, label-aware costs")
        ->check(kInputFile);
    c->add_flag("--match-water", q_.match_water, "With --labels: match water like any surface");
    c->add_option("--threads", threads_, "Threads (OpenMP and OpenCV; default and 0: all)")->check(kThreadCount);
    c->footer(
        "Images with a nodata value get a validity mask: no-data pixels are never matched and come out NaN.\n"
        "The output rasters keep the left image's georeferencing, if any.");
  }

  void Execute() override {
    UseThreads(threads_);
    if (range_.empty()) {
      range_ = {-64, 63};
      LogWarning("no --disparity-range given: searching [-64, 63]");
    }
    MatchFilesRequest q = q_;
    q.opencv_sgbm = method_ == "opencv-sgbm";
    if (!q.opencv_sgbm) EnumFromName(method_, &q.sgm.aggregation);  // --method checks the name
    q.sgm.min_disparity = range_[0];
    q.sgm.max_disparity = range_[1];
    q.wls = q.wls || q.wls_options.fill || q.wls_options.keep_input;
    ProgressLine line;
    line.quiet = common_.quiet;
    const MatchFilesResult r = MatchFiles(q, Progress(&StderrProgress, &line));
    if (common_.json) {
      std::cout << RecordToJson(r).dump(2) << "\n";
    } else if (!common_.quiet) {
      std::fprintf(stderr, "satstereo: match: %s\n", r.matching.BriefReport().c_str());
    }
  }

 private:
  MatchFilesRequest q_;  // what the flags write
  std::string method_ = "sgm";
  std::vector<int> range_;
  int threads_ = 0;
};

}  // namespace

std::unique_ptr<Command> MakeMatchCommand() { return std::make_unique<MatchCommand>(); }

}  // namespace satstereo::cli
