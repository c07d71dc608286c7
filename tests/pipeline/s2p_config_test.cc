// s2p's config.json read as a satstereo run (pipeline/s2p_config.h).

#include "satstereo/pipeline/s2p_config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

TEST(S2pConfig, ReadsImagesRoiResolutionTilesAndOutput) {
  const nlohmann::json j = nlohmann::json::parse(R"({
    "out_dir": "../out/pair",
    "images": [{"img": "img_01.tif"}, {"img": "/abs/img_02.tif", "rpc": "rpc_02.txt"}],
    "roi": {"x": 150, "y": 160, "w": 700, "h": 710},
    "horizontal_margin": 20, "tile_size": 300, "disp_range_method": "sift",
    "dsm_resolution": 0.5, "out_crs": "epsg:32740"})");
  const S2pConfig s = S2pConfigFromJson(j, "/data/pair/config.json");
  ASSERT_EQ(s.config.images.size(), 2u);
  EXPECT_EQ(s.config.images[0], "/data/pair/img_01.tif");  // relative to the file's folder, as s2p
  EXPECT_EQ(s.config.images[1], "/abs/img_02.tif:/data/pair/rpc_02.txt");
  ASSERT_TRUE(s.config.roi_px.has_value());
  EXPECT_EQ(*s.config.roi_px, (std::array<double, 4>{150, 160, 700, 710}));
  EXPECT_EQ(s.config.resolution_m, 0.5);
  EXPECT_EQ(s.config.tile_size_px, 300);
  EXPECT_EQ(s.config.epsg, 32740);
  EXPECT_EQ(s.out_dir, "/data/out/pair");
  EXPECT_EQ(s.ignored, (std::vector<std::string>{"disp_range_method", "horizontal_margin"}));
  // The rest keeps satstereo's defaults.
  EXPECT_EQ(s.config.matching.p2_gamma, PipelineConfig{}.matching.p2_gamma);
}

TEST(S2pConfig, FullImageUtmZoneAndSmallTiles) {
  const S2pConfig s = S2pConfigFromJson(
      nlohmann::json::parse(
          R"({"images": [{"img": "a.tif"}, {"img": "b.tif"}], "full_img": true, "utm_zone": "31s", "tile_size": 20})"),
      "/d/c.json");
  EXPECT_FALSE(s.config.roi_px.has_value());
  EXPECT_EQ(s.config.epsg, 32731);
  // Any projected CRS in metres, as PipelineConfig::epsg.
  EXPECT_EQ(
      S2pConfigFromJson(nlohmann::json::parse(R"({"images": [{"img": "a"}, {"img": "b"}], "out_crs": "EPSG:2154"})"),
                        "/d/config.json")
          .config.epsg,
      2154);
  EXPECT_EQ(s.config.tile_size_px, 64);  // a hint, held to satstereo's least tile
  EXPECT_TRUE(s.out_dir.empty());
}

TEST(S2pConfig, RefusesWhatItCannotMeanNamingTheKey) {
  const auto refuses = [](const char* text, std::vector<std::string> words) {
    return test::ThrowsError([&] { S2pConfigFromJson(nlohmann::json::parse(text), "/d/config.json"); },
                             ErrorCategory::kInvalidInput, words);
  };
  EXPECT_TRUE(refuses(R"({"roi": {"x": 0, "y": 0, "w": 9, "h": 9}})", {"/d/config.json", "images", "missing"}));
  EXPECT_TRUE(refuses(R"({"images": "a.tif"})", {"images", "array"}));
  EXPECT_TRUE(refuses(R"({"images": [{"img": 3}, {"img": "b"}]})", {"images[0]", "img"}));
  EXPECT_TRUE(refuses(R"({"images": [{"img": "a"}, {"img": "b"}], "roi": {"x": 0, "y": 0, "w": 9}})", {"roi.h"}));
  EXPECT_TRUE(
      refuses(R"({"images": [{"img": "a"}, {"img": "b"}], "dsm_resolution": "half"})", {"dsm_resolution", "number"}));
  EXPECT_TRUE(refuses(R"({"images": [{"img": "a"}, {"img": "b"}], "roi_geojson": {}})", {"roi_geojson", "--aoi"}));
  EXPECT_TRUE(refuses(R"({"images": [{"img": "a"}, {"img": "b"}], "out_crs": "epsg:4326"})",
                      {"/d/config.json", "epsg", "not a projected CRS"}));
  EXPECT_TRUE(refuses(R"({"images": [{"img": "a"}, {"img": "b"}], "out_crs": "+proj=utm +zone=31"})", {"out_crs"}));
  EXPECT_TRUE(refuses(R"({"images": [{"img": "a"}]})", {"at least two images"}));
  EXPECT_TRUE(
      refuses(R"({"images": [{"img": "a"}, {"img": "b"}], "roi": {"x": 0, "y": 0, "w": 0, "h": 5}})", {"roi_px"}));
}

TEST(S2pConfig, RefusesATileSizeOrCodeItWouldHaveBent) {
  // "tile_size": 1e12 or -300 became 64 (an undefined conversion); "epsg:32740abc" was read as 32740; a
  // key given twice took its last value.
  const auto refuses = [](const char* text, std::vector<std::string> words) {
    return test::ThrowsError([&] { S2pConfigFromJson(nlohmann::json::parse(text), "/d/config.json"); },
                             ErrorCategory::kInvalidInput, words);
  };
  for (const char* size : {"1e12", "-300", "0", "300.5", "8193"}) {
    const std::string text = std::string(R"({"images": [{"img": "a"}, {"img": "b"}], "tile_size": )") + size + "}";
    EXPECT_TRUE(refuses(text.c_str(), {"tile_size", "[1, 8192]"})) << size;
  }
  for (const char* crs : {"epsg:32740abc", "epsg:", "epsg: 32740", "epsg:32740.0"}) {
    const std::string text = std::string(R"({"images": [{"img": "a"}, {"img": "b"}], "out_crs": ")") + crs + "\"}";
    EXPECT_TRUE(refuses(text.c_str(), {"out_crs", "not understood"})) << crs;
  }
  test::TempDir dir;
  std::ofstream(dir.File("config.json"))
      << R"({"images": [{"img": "a"}, {"img": "b"}], "tile_size": 300, "tile_size": 500})";
  EXPECT_TRUE(test::ThrowsError([&] { ReadS2pConfigFile(dir.File("config.json")); }, ErrorCategory::kInvalidInput,
                                {"config.json", "\"tile_size\" is given twice"}));
}

}  // namespace
}  // namespace satstereo
