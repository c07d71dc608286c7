// satstereo rpc project IMAGE LON LAT H | -   and   satstereo rpc localize IMAGE COL ROW H | -

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.h"
#include "command.h"
#include "point_input.h"
#include "satstereo/core/error.h"
#include "satstereo/core/log.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rpc/rpc_model.h"
#include "satstereo/rpc/rpc_validity.h"

namespace satstereo::cli {

namespace {

// Ground points outside the RPC's validity volume (normalized coordinates beyond +-1 with a 10%
// margin) are extrapolated: still computed, but the user should know.
int CountOutsideVolume(const RpcModel& rpc, const std::vector<std::array<double, 3>>& points) {
  int outside = 0;
  for (const auto& p : points) {
    const double x = (p[0] - rpc.lon_off) / rpc.lon_scale;
    const double y = (p[1] - rpc.lat_off) / rpc.lat_scale;
    const double z = (p[2] - rpc.height_off) / rpc.height_scale;
    if (std::abs(x) > 1.1 || std::abs(y) > 1.1 || std::abs(z) > 1.1) ++outside;
  }
  return outside;
}

// A result that is not a position (non-finite, a latitude past the pole) names its point.
void RefuseImpossible(const std::vector<double>& a, const std::vector<double>& b, bool project) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool ok = std::isfinite(a[i]) && std::isfinite(b[i]) && (project || std::abs(b[i]) <= 90.0);
    if (!ok) {
      throw Error(ErrorCategory::kNumericalFailure, "point " + std::to_string(i + 1) + ": the RPC gives no " +
                                                        (project ? "pixel" : "ground point") + " there (" +
                                                        std::to_string(a[i]) + ", " + std::to_string(b[i]) + ")");
    }
  }
}

// Both commands: IMAGE, three numbers or "-", --rpc, --json, -q.
class RpcPointsCommand : public LeafCommand {
 public:
  enum class Direction { kProject, kLocalize };
  explicit RpcPointsCommand(Direction direction)
      : LeafCommand(direction == Direction::kProject ? "project" : "localize",
                    direction == Direction::kProject
                        ? "Pixel (col row) of ground points (lon lat in degrees, h in metres)"
                        : "Ground point (lon lat) of pixels (col row) at height h"),
        direction_(direction) {}

  void AddOptions(CLI::App* command) override {
    const bool project = direction_ == Direction::kProject;
    command->add_option("image", image_, "Image whose RPC is used")->required();
    command
        ->add_option("point", point_args_,
                     project ? "LON LAT H, or - to read 'lon lat h' lines from stdin"
                             : "COL ROW H, or - to read 'col row h' lines from stdin")
        ->required()
        ->expected(1, 3);
    AddRpcOption(command, &rpc_file_);
    command->footer(
        "Pixels: first pixel centre at (0, 0) (RPC00B convention; GDAL's RPC transformer reports +0.5).\n"
        "Heights: metres above the WGS 84 ellipsoid.");
  }

  void Execute() override {
    const bool project = direction_ == Direction::kProject;
    const auto points = ReadPoints(point_args_, project ? "LON LAT H" : "COL ROW H", std::cin);
    const RpcModel rpc = ReadRpc(image_, rpc_file_);
    const std::size_t n = points.size();
    std::vector<double> a(n), b(n), h(n), out_a(n), out_b(n);
    for (std::size_t i = 0; i < n; ++i) {
      a[i] = points[i][0];
      b[i] = points[i][1];
      h[i] = points[i][2];
    }
    if (project) {
      RefuseFarOutsideVolume(rpc, a, b, h);
      const int outside = CountOutsideVolume(rpc, points);
      if (outside > 0) {
        LogWarning(std::to_string(outside) + " of " + std::to_string(n) +
                   " point(s) lie outside the RPC validity volume; their pixels are extrapolated");
      }
      rpc.ProjectBatch(a, b, h, out_a, out_b);
    } else {
      RefuseFarOutsideVolume(rpc, {}, {}, h);
      rpc.LocalizeBatch(a, b, h, out_a, out_b);
      // Every point must converge: name the first one that did not (never print a silent NaN).
      for (std::size_t i = 0; i < n; ++i) {
        if (std::isnan(out_a[i]) || std::isnan(out_b[i])) {
          double lon = 0, lat = 0;
          rpc.Localize(a[i], b[i], h[i], &lon, &lat);  // throws the error that names the pixel
        }
      }
    }
    RefuseImpossible(out_a, out_b, project);
    if (!project) RefuseFarOutsideVolume(rpc, out_a, out_b, h);  // a pixel far from what the RPC covers
    Print(points, out_a, out_b);
  }

 private:
  void Print(const std::vector<std::array<double, 3>>& in, const std::vector<double>& out_a,
             const std::vector<double>& out_b) const {
    const bool project = direction_ == Direction::kProject;
    if (common_.json) {
      nlohmann::json list = nlohmann::json::array();
      for (std::size_t i = 0; i < in.size(); ++i) {
        if (project) {
          list.push_back(
              {{"lon_deg", in[i][0]}, {"lat_deg", in[i][1]}, {"h_m", in[i][2]}, {"col", out_a[i]}, {"row", out_b[i]}});
        } else {
          list.push_back(
              {{"col", in[i][0]}, {"row", in[i][1]}, {"h_m", in[i][2]}, {"lon_deg", out_a[i]}, {"lat_deg", out_b[i]}});
        }
      }
      std::cout << nlohmann::json{{"points", list}}.dump(2) << "\n";
      return;
    }
    for (std::size_t i = 0; i < in.size(); ++i) {
      // 1e-9 px and 1e-12 deg (~0.1 um): the text keeps the model's precision.
      if (project) {
        std::printf("%.9f %.9f\n", out_a[i], out_b[i]);
      } else {
        std::printf("%.12f %.12f\n", out_a[i], out_b[i]);
      }
    }
  }

  Direction direction_;
  std::string image_;
  std::vector<std::string> point_args_;
  std::string rpc_file_;
};

}  // namespace

std::unique_ptr<Command> MakeRpcProjectCommand() {
  return std::make_unique<RpcPointsCommand>(RpcPointsCommand::Direction::kProject);
}
std::unique_ptr<Command> MakeRpcLocalizeCommand() {
  return std::make_unique<RpcPointsCommand>(RpcPointsCommand::Direction::kLocalize);
}

}  // namespace satstereo::cli
