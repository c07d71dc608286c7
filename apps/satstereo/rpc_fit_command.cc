// satstereo rpc fit IMAGE [--window X Y W H] [--height-range HMIN HMAX] [--json]

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.h"
#include "command.h"
#include "satstereo/core/error.h"
#include "satstereo/io/image_metadata.h"
#include "satstereo/io/options_json.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rpc/projection_fit.h"

namespace satstereo::cli {

namespace {

template <int N>
nlohmann::json Rows(const Eigen::Matrix<double, N, 4>& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < N; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

nlohmann::json Rows3(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

// Window sizes of the residual table: powers of two from 128 up to the image's larger side.
std::vector<int> TableSizes(int width, int height) {
  std::vector<int> sizes;
  for (int s = 128; s <= 2 * std::max(width, height) && s <= 65536; s *= 2) {
    sizes.push_back(s);
    if (s >= std::max(width, height)) break;
  }
  return sizes;
}

class RpcFitCommand : public LeafCommand {
 public:
  RpcFitCommand()
      : LeafCommand("fit",
                    "Fit a 3x4 projection (and an affine camera) to the RPC over a window, in a local ENU frame") {}

  void AddOptions(CLI::App* command) override {
    command->add_option("image", image_, "Image whose RPC is fitted")->required();
    command->add_option("--window", window_, "Window X Y W H in full-image pixels (default: the whole image)")
        ->expected(4);
    command
        ->add_option("--height-range", heights_,
                     "Ellipsoidal heights HMIN HMAX in metres (default: the RPC's HEIGHT_OFF +- HEIGHT_SCALE)")
        ->expected(2);
    command->add_option("--target-px", target_px_, "Max residual target of the window-size recommendation")
        ->check(kPositiveFinite);
    command->add_flag("--decompose", decompose_, "Also print P = K [R | t] and the camera centre");
    AddRpcOption(command, &rpc_file_);
    command->footer(
        "The ENU frame is centred on the window's centre pixel localized at the middle height. P maps\n"
        "(E, N, U, 1) in metres to homogeneous pixels, first pixel centre at (0, 0). Residuals are\n"
        "measured on a check grid denser than (and offset from) the fit grid.");
  }

  void Execute() override {
    const ImageMetadata metadata = ReadImageMetadata(image_);
    const RpcModel rpc = ReadRpc(image_, rpc_file_);
    ImageWindow window{0, 0, static_cast<double>(metadata.width), static_cast<double>(metadata.height)};
    if (!window_.empty()) window = ImageWindow{window_[0], window_[1], window_[2], window_[3]};
    double hmin = rpc.height_off - rpc.height_scale, hmax = rpc.height_off + rpc.height_scale;
    if (!heights_.empty()) {
      hmin = heights_[0];
      hmax = heights_[1];
    }
    const ProjectionFit fit = FitProjection(rpc, window, hmin, hmax);
    const AffineCameraFit affine = FitAffineCamera(rpc, window, hmin, hmax);
    const ImagePoint centre{window.x + 0.5 * (window.width - 1), window.y + 0.5 * (window.height - 1)};
    const WindowRecommendation table =
        RecommendWindowSize(rpc, centre, hmin, hmax, target_px_, TableSizes(metadata.width, metadata.height));
    if (common_.json) {
      PrintJson(fit, affine, table);
    } else {
      PrintText(fit, affine, table);
    }
  }

 private:
  void PrintJson(const ProjectionFit& fit, const AffineCameraFit& affine, const WindowRecommendation& table) const {
    const auto& o = fit.frame.origin();
    nlohmann::json j;
    j["image"] = image_;
    j["projection"] = Rows<3>(fit.P);
    j.update(RecordToJson(fit.summary));
    j["window"] = {fit.window.x, fit.window.y, fit.window.width, fit.window.height};
    j["height_range"] = {fit.min_height_m, fit.max_height_m};
    j["enu_origin"] = {{"lon_deg", o.lon_deg}, {"lat_deg", o.lat_deg}, {"h_m", o.h_m}};
    j["affine"] = RecordToJson(affine.summary);
    j["affine"]["matrix"] = Rows<2>(affine.A);
    if (decompose_) {
      const ProjectionDecomposition d = DecomposeProjection(fit.P);
      j["decomposition"] = {{"K", Rows3(d.K)},
                            {"R", Rows3(d.R)},
                            {"t", {d.t.x(), d.t.y(), d.t.z()}},
                            {"camera_centre_enu_m", {d.camera_centre.x(), d.camera_centre.y(), d.camera_centre.z()}}};
    }
    nlohmann::json sizes = nlohmann::json::array();
    for (const auto& row : table.table) {
      sizes.push_back({{"size_px", row.size_px},
                       {"projective_rms_px", row.projective_rms_px},
                       {"projective_max_px", row.projective_max_px},
                       {"affine_rms_px", row.affine_rms_px},
                       {"affine_max_px", row.affine_max_px}});
    }
    j["window_sizes"] = sizes;
    j["recommended_window_px"] = {{"target_max_px", target_px_},
                                  {"projective", table.largest_projective_px},
                                  {"affine", table.largest_affine_px}};
    std::cout << j.dump(2) << "\n";
  }

  void PrintText(const ProjectionFit& fit, const AffineCameraFit& affine, const WindowRecommendation& table) const {
    const auto& o = fit.frame.origin();
    std::printf("%s\n", image_.c_str());
    std::printf("  window       x %.1f y %.1f, %.0f x %.0f px; heights %.1f .. %.1f m\n", fit.window.x, fit.window.y,
                fit.window.width, fit.window.height, fit.min_height_m, fit.max_height_m);
    std::printf("  ENU origin   lon %.9f lat %.9f h %.3f m\n", o.lon_deg, o.lat_deg, o.h_m);
    std::printf("  projection   (E N U 1 in metres -> homogeneous pixels)\n");
    for (int r = 0; r < 3; ++r) {
      std::printf("    % .12e % .12e % .12e % .12e\n", fit.P(r, 0), fit.P(r, 1), fit.P(r, 2), fit.P(r, 3));
    }
    std::printf(
        "  residual     RMS %.4f px, max %.4f px over %d check points (%d fit points, %s, %d iterations, %.1f ms)\n",
        fit.summary.rms_px, fit.summary.max_px, fit.summary.num_check_points, fit.summary.num_fit_points,
        fit.summary.termination.c_str(), fit.summary.iterations, 1e3 * fit.summary.seconds);
    std::printf("  affine       RMS %.4f px, max %.4f px\n", affine.summary.rms_px, affine.summary.max_px);
    if (decompose_) {
      const ProjectionDecomposition d = DecomposeProjection(fit.P);
      std::printf("  K            [%.6g %.6g %.6g; 0 %.6g %.6g; 0 0 %.6g]\n", d.K(0, 0), d.K(0, 1), d.K(0, 2),
                  d.K(1, 1), d.K(1, 2), d.K(2, 2));
      std::printf("  centre       E %.1f N %.1f U %.1f m\n", d.camera_centre.x(), d.camera_centre.y(),
                  d.camera_centre.z());
    }
    std::printf("  window size  projective RMS/max px    affine RMS/max px   (same centre and heights)\n");
    for (const auto& row : table.table) {
      std::printf("    %6d     %8.4f %8.4f          %8.4f %8.4f\n", row.size_px, row.projective_rms_px,
                  row.projective_max_px, row.affine_rms_px, row.affine_max_px);
    }
    std::printf("  largest window with max residual <= %.3g px: projective %d px, affine %d px\n", target_px_,
                table.largest_projective_px, table.largest_affine_px);
  }

  std::string image_;
  std::vector<double> window_;
  std::vector<double> heights_;
  double target_px_ = 0.05;
  bool decompose_ = false;
  std::string rpc_file_;
};

}  // namespace

std::unique_ptr<Command> MakeRpcFitCommand() { return std::make_unique<RpcFitCommand>(); }

}  // namespace satstereo::cli
