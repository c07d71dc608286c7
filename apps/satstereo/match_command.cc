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

class MatchCommand : public Command {
 public:
  CLI::App* Register(CLI::App* app) override {
    CLI::App* c = app->add_subcommand(
        "match", "Dense disparity of a rectified pair (SGM or MGM on census and/or AD costs, WLS, semantic prior)");
    c->add_option("left", left_, "Rectified left image (8- or 16-bit)")->required()->check(kInputFile);
    c->add_option("right", right_, "Rectified right image, same size")->required()->check(kInputFile);
    c->add_option("--out", out_, "Left disparity, Float32 GeoTIFF (NaN = invalid); x_right = x_left - d")->required();
    c->add_option("--confidence", confidence_, "Confidence GeoTIFF (default: OUT with _confidence.tif)");
    c->add_option("--right-out", right_out_, "Also write the right disparity (integer, from the same costs)");
    c->add_option("--method", method_,
                  "sgm, mgm (Facciolo 2015; --paths 4 or 8 directions) or opencv-sgbm (OpenCV StereoSGBM "
                  "MODE_HH, the baseline)")
        ->check(CLI::IsMember({"sgm", "mgm", "opencv-sgbm"}));
    c->add_option("--disparity-range", range_, "DMIN DMAX, inclusive, may be negative (default -64 63)")->expected(2);
    AddOptionFlags(c, &sgm_, [](const char* key) {
      // The range is --disparity-range; --method also offers OpenCV's matcher.
      return std::strcmp(key, "min_disparity") != 0 && std::strcmp(key, "max_disparity") != 0 &&
             std::strcmp(key, "method") != 0;
    });
    c->get_option("--paths")->check(CLI::IsMember({4, 8, 16}));
    c->add_flag("--wls", wls_, "Edge-aware WLS filtering (OpenCV ximgproc) of the disparity");
    AddOptionFlags(c, &wls_options_, "wls-");
    c->add_option("--labels", labels_, "Left semantic labels (US3D codes, 8-bit): water invalid, label-aware costs")
        ->check(kInputFile);
    c->add_flag("--match-water", match_water_, "With --labels: match water like any surface");
    c->add_option("--threads", threads_, "Threads (OpenMP and OpenCV; default and 0: all)")->check(kThreadCount);
    AddCommonOptions(c, &common_);
    c->footer(
        "Images with a nodata value get a validity mask: no-data pixels are never matched and come out NaN.\n"
        "The output rasters keep the left image's georeferencing, if any.");
    return c;
  }

  void Run() override {
    InstallStderrLog(common_.quiet);
    UseThreads(threads_);
    if (range_.empty()) {
      range_ = {-64, 63};
      LogWarning("no --disparity-range given: searching [-64, 63]");
    }
    MatchFilesRequest q;
    q.left_image = left_;
    q.right_image = right_;
    q.disparity = out_;
    q.confidence = confidence_;
    q.right_disparity = right_out_;
    q.left_labels = labels_;
    q.match_water = match_water_;
    q.opencv_sgbm = method_ == "opencv-sgbm";
    q.sgm = sgm_;
    if (!q.opencv_sgbm) EnumFromName(method_, &q.sgm.aggregation);  // --method checks the name
    q.sgm.min_disparity = range_[0];
    q.sgm.max_disparity = range_[1];
    q.wls = wls_ || wls_options_.fill || wls_options_.keep_input;
    q.wls_options = wls_options_;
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
  std::string left_, right_, out_, confidence_, right_out_;
  std::string method_ = "sgm";
  std::vector<int> range_;
  int threads_ = 0;
  std::string labels_;
  bool match_water_ = false;
  bool wls_ = false;
  WlsOptions wls_options_;
  SgmOptions sgm_;
  CommonOptions common_;
};

}  // namespace

std::unique_ptr<Command> MakeMatchCommand() { return std::make_unique<MatchCommand>(); }

}  // namespace satstereo::cli
