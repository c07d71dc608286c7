#pragma once

// The WHU-TLC ZY-3 dev blocks (../shared/data/whu_tlc_dev) as the e2e tests run them: a block's three
// views through RunPipeline with default settings, and its ground truth as points (each valid pixel
// of view 0's height map, localized with view 0's RPC at its height).

#include <array>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "satstereo/geo/utm.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/pipeline/pipeline.h"

namespace satstereo {

inline const std::array<const char*, 2> kZy3Blocks = {"base0126block0066", "base0126block0067"};

struct BlockRun {
  nlohmann::json report;
  double seconds = 0;
};

inline BlockRun RunBlock(const std::string& root, const std::string& block,
                         const std::vector<std::array<int, 2>>& pairs, const std::string& out) {
  PipelineConfig config;
  for (int v = 0; v < 3; ++v) {
    const std::string image = root + "/image/" + std::to_string(v) + "/" + block + ".png";
    const std::string rpc = root + "/rpc/" + std::to_string(v) + "/" + block + ".rpc";
    config.images.push_back(image + ":" + rpc);
  }
  config.pairs = pairs;
  const PipelineSummary summary = RunPipeline(config, out);
  std::ifstream report_file(summary.report);
  return {nlohmann::json::parse(report_file), summary.seconds};
}

// A valid pixel of view 0's ground truth, localized with view 0's RPC at its true height.
struct TruthPoint {
  MapPoint ground;
  double height_m;
};

inline std::vector<TruthPoint> TruthPoints(const std::string& root, const std::string& block, const UtmZone& zone) {
  const RpcModel rpc0 = ReadRpcFile(root + "/rpc/0/" + block + ".rpc");
  const Image<float> truth = RasterDataset(root + "/height/0/" + block + ".pfm.vrt").Read<float>();
  std::vector<TruthPoint> points;
  for (int y = 0; y < truth.height(); ++y) {
    for (int x = 0; x < truth.width(); ++x) {
      const float h = truth(x, y);
      if (!(h > -999) || !std::isfinite(h)) continue;
      double lon = 0, lat = 0;
      rpc0.Localize(x, y, h, &lon, &lat);
      points.push_back({GeodeticToUtm(lon, lat, zone), h});
    }
  }
  return points;
}

}  // namespace satstereo
