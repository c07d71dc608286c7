// satstereo rectify LEFT RIGHT --window X Y W H | --aoi LON_MIN LAT_MIN LON_MAX LAT_MAX --out DIR
//                  --height-range HMIN HMAX [--labels L] [--gt-dsm DSM] [a flag for every RectifyOptions field]
//                  [--json]

#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.h"
#include "command.h"
#include "option_flags.h"
#include "satstereo/core/error.h"
#include "satstereo/rectify/rectify_files.h"

namespace satstereo::cli {

namespace {

class RectifyCommand : public LeafCommand {
 public:
  RectifyCommand()
      : LeafCommand("rectify", "Epipolar rectification of a tile of an RPC pair (affine, de Franchis et al. 2014)") {}

  void AddOptions(CLI::App* c) override {
    c->add_option("left", request_.left_image, "Left image (its RPC, or --left-rpc)")->required()->check(kInputFile);
    c->add_option("right", request_.right_image, "Right image")->required()->check(kInputFile);
    auto* window = c->add_option("--window", window_, "Tile of the left image: X Y W H (pixels)")->expected(4);
    auto* aoi = c->add_option("--aoi", aoi_, "Tile as LON_MIN LAT_MIN LON_MAX LAT_MAX (degrees)")->expected(4);
    window->excludes(aoi);
    auto* heights =
        c->add_option("--height-range", heights_, "HMIN HMAX: ellipsoidal heights of the tile (metres)")->expected(2);
    auto* dem = c->add_option("--dem", request_.dem,
                              "DEM for the height range when none is given (e.g. SRTM); without either, the disparity "
                              "range comes from SIFT matches")
                    ->check(kInputFile);
    heights->excludes(dem);
    c->add_option("--geoid", request_.geoid, "Geoid grid the DEM's heights are above (e.g. EGM96 .gtx for SRTM)")
        ->check(kInputFile);
    c->add_option("--dem-margin", request_.dem_margin_m, "Metres added on both sides of the DEM's heights");
    c->add_option("--out", out_, "Output folder (created if missing)")->required();
    c->add_option("--left-rpc", request_.left_rpc, "External RPC file of the left image")->check(kInputFile);
    c->add_option("--right-rpc", request_.right_rpc, "External RPC file of the right image")->check(kInputFile);
    c->add_option("--labels", request_.left_labels, "Left label image (UInt8, US3D codes), resampled nearest")
        ->check(kInputFile);
    c->add_option("--gt-dsm", request_.ground_truth_dsm,
                  "Ground-truth DSM (ellipsoidal heights): writes gt_disparity.tif (disparity, vertical parallax)")
        ->check(kInputFile);
    c->add_flag_callback(
        "--no-pointing-correction", [this] { request_.correct_pointing = false; },
        "Keep the RPCs' relative pointing (default: corrected from SIFT matches)");
    AddOptionFlags(c, &request_.options, "");
    c->footer(
        "Writes left.tif, right.tif, left_mask.tif, right_mask.tif, [left_labels.tif], [gt_disparity.tif]\n"
        "and rectification.json (maps full image -> rectified, disparity range, residual parallax).");
    c->callback([this] {
      if (window_.empty() && aoi_.empty()) throw CLI::ValidationError("--window", "give --window or --aoi");
    });
  }

  void Execute() override {
    if (!window_.empty()) request_.window = PixelWindow{window_[0], window_[1], window_[2], window_[3]};
    if (!aoi_.empty()) request_.aoi = LonLatBox{aoi_[0], aoi_[1], aoi_[2], aoi_[3]};
    request_.has_height_range = !heights_.empty();
    if (request_.has_height_range) {
      request_.min_h = heights_[0];
      request_.max_h = heights_[1];
    }
    const RectifyFilesResult result = RectifyFiles(request_, out_);
    const Rectification& r = result.rect;
    if (common_.json) {
      std::ifstream in(result.json);
      std::cout << nlohmann::json::parse(in).dump(2) << "\n";
      return;
    }
    std::printf("%s\n", result.json.c_str());
    std::printf("  tile         %d %d %d %d of %s\n", r.tile.x, r.tile.y, r.tile.width, r.tile.height,
                request_.left_image.c_str());
    std::printf("  crops        left %d x %d, right %d x %d\n", r.width, r.height, r.right_width, r.right_height);
    std::printf("  disparities  [%d, %d] for heights [%.1f, %.1f] m (%s)\n", r.min_disparity, r.max_disparity,
                r.min_h_m, r.max_h_m, result.height_range_source.c_str());
    std::printf("  residual     RMS %.4f px, max %.4f px (%d virtual correspondences)\n", r.residual_rms_px,
                r.residual_max_px, r.num_correspondences);
    const PointingCorrection& p = result.pointing;
    if (p.applied) {
      std::printf("  pointing     shift %.3f px from %d SIFT matches (%d inliers): |dv| median %.3f -> %.3f px\n",
                  p.shift_px, p.matches, p.inliers, p.before_median_abs_px, p.after_median_abs_px);
    } else {
      std::printf("  pointing     not corrected: %s\n", p.note.c_str());
    }
  }

 private:
  RectifyFilesRequest request_;
  std::vector<int> window_;
  std::vector<double> aoi_, heights_;
  std::string out_;
};

}  // namespace

std::unique_ptr<Command> MakeRectifyCommand() { return std::make_unique<RectifyCommand>(); }

}  // namespace satstereo::cli
