// The pipeline's JSON configuration: a partial block keeps the pipeline's own defaults for the keys it
// leaves out, unknown keys are named, and the effective configuration reads back to itself.

#include "satstereo/pipeline/pipeline_config_json.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

TEST(PipelineConfig, APartialFusionBlockKeepsThePipelineDefaults) {
  const PipelineConfig defaults;
  ASSERT_EQ(defaults.fusion.label_fusion, LabelFusion::kWeightedVote);
  const PipelineConfig c = PipelineConfigFromJson(nlohmann::json::parse(R"({"fusion": {"min_points": 3}})"), "t.json");
  EXPECT_EQ(c.fusion.min_points, 3);
  // label_fusion is read through a name: leaving it out must not reset it to the library's default.
  EXPECT_EQ(c.fusion.label_fusion, LabelFusion::kWeightedVote);
  EXPECT_EQ(c.fusion.support_below, defaults.fusion.support_below);
  EXPECT_EQ(c.fusion.max_hole_cells, defaults.fusion.max_hole_cells);
  const PipelineConfig median =
      PipelineConfigFromJson(nlohmann::json::parse(R"({"fusion": {"label_fusion": "median"}})"), "t.json");
  EXPECT_EQ(median.fusion.label_fusion, LabelFusion::kMedianSample);
}

// epsg takes any projected CRS in metres with east and north axes; utm_epsg, its old name, still reads.
TEST(PipelineConfig, EpsgIsAnyProjectedCrsInMetres) {
  const auto config = [](const char* text) { return PipelineConfigFromJson(nlohmann::json::parse(text), "t.json"); };
  EXPECT_EQ(config(R"({"utm_epsg": 32631})").epsg, 32631);
  EXPECT_TRUE(test::ThrowsError([&] { config(R"({"utm_epsg": 32631, "epsg": 2154})"); }, ErrorCategory::kInvalidInput,
                                {"t.json", "epsg", "utm_epsg", "not both"}));
  std::string why;
  for (const int good : {32631, 32761, 2154, 3086, 27700}) {
    PipelineConfig c;
    c.images = {"a.tif", "b.tif"};
    c.epsg = good;
    EXPECT_TRUE(c.Check(&why)) << good << ": " << why;
  }
  const std::pair<int, const char*> bad[] = {{4326, "not a projected CRS"},    // WGS 84 geographic
                                             {2236, "not metres"},             // Florida East, US feet
                                             {3413, "east and north axes"},    // polar stereographic
                                             {999999, "not a CRS in PROJ's"},  // no such code
                                             {-3, "an EPSG code or 0"}};
  for (const auto& [code, needle] : bad) {
    PipelineConfig c;
    c.images = {"a.tif", "b.tif"};
    c.epsg = code;
    EXPECT_FALSE(c.Check(&why)) << code;
    EXPECT_NE(why.find(needle), std::string::npos) << code << ": " << why;
    EXPECT_NE(why.find("epsg"), std::string::npos) << why;
  }
}

TEST(PipelineConfig, UnknownKeysAreNamed) {
  EXPECT_TRUE(test::ThrowsError(
      [&] { PipelineConfigFromJson(nlohmann::json::parse(R"({"fusion": {"min_point": 3}})"), "t.json"); },
      ErrorCategory::kInvalidInput, {"min_point", "t.json"}));
}

// Numbers are converted only when they fit: no wrap-around modulo 2^32, no fraction dropped, no
// boolean taken for 1 (each was accepted silently).
TEST(PipelineConfig, NumbersThatDoNotFitTheirKeyAreRefused) {
  const auto refused = [](const char* text, const std::string& needle) {
    try {
      PipelineConfigFromJson(nlohmann::json::parse(text), "t.json");
      ADD_FAILURE() << "accepted " << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::kInvalidInput) << text;
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << text << ": " << e.what();
    }
  };
  refused(R"({"epsg": 4295000036})", "epsg must be a whole number in [-2147483648, 2147483647], got 4295000036");
  refused(R"({"tile_size_px": 1e12})", "tile_size_px must be a whole number");
  refused(R"({"tile_size_px": 8.7})", "tile_size_px must be a whole number, got 8.7");
  refused(R"({"threads": true})", "threads must be a whole number, got true");
  refused(R"({"write_cloud": 1})", "write_cloud must be true or false, got 1");
  refused(R"({"resolution_m": "0.5"})", "resolution_m must be a finite number");
  refused(R"({"pairs": [[0, 1.5]]})", "pairs [0] [1] must be a whole number");
  refused(R"({"aoi_map": [1, 2, 3]})", "aoi_map must be a list of 4");
  // What fits is read: an integer for a real number, a real number written with an exponent.
  const PipelineConfig c =
      PipelineConfigFromJson(nlohmann::json::parse(R"({"resolution_m": 1, "height_margin_m": 2.5e1})"), "t.json");
  EXPECT_EQ(c.resolution_m, 1.0);
  EXPECT_EQ(c.height_margin_m, 25.0);
}

// Label lists are numbers 0 - 255: a larger one is named rather than wrapped to another label.
TEST(PipelineConfig, GroundLabelsAreLabelCodes) {
  const PipelineConfig c =
      PipelineConfigFromJson(nlohmann::json::parse(R"({"fusion": {"ground_labels": [2, 17]}})"), "t.json");
  EXPECT_EQ(c.fusion.ground_labels, (std::vector<std::uint8_t>{2, 17}));
  EXPECT_TRUE(PipelineConfigFromJson(nlohmann::json::parse(R"({"fusion": {"ground_labels": []}})"), "t.json")
                  .fusion.ground_labels.empty());
  EXPECT_EQ(PipelineConfig{}.fusion.canopy_labels, (std::vector<std::uint8_t>{5}));
  EXPECT_EQ(PipelineConfigFromJson(nlohmann::json::parse(R"({"fusion": {"canopy_labels": [3, 4, 5]}})"), "t.json")
                .fusion.canopy_labels,
            (std::vector<std::uint8_t>{3, 4, 5}));
  EXPECT_TRUE(test::ThrowsError(
      [&] { PipelineConfigFromJson(nlohmann::json::parse(R"({"fusion": {"ground_labels": [2, 258]}})"), "t.json"); },
      ErrorCategory::kInvalidInput, {"fusion.ground_labels", "258"}));
  try {
    PipelineConfigFromJson(nlohmann::json::parse(R"({"fusion": {"canopy_labels": [-1]}})"), "t.json");
    FAIL() << "accepted label -1";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fusion.canopy_labels holds -1"), std::string::npos) << e.what();
  }
  EXPECT_EQ(PipelineConfig{}.label_consistency.labels, (std::vector<std::uint8_t>{6}));
  EXPECT_EQ(PipelineConfig{}.flat_regions.labels, (std::vector<std::uint8_t>{9}));
  const PipelineConfig flat = PipelineConfigFromJson(
      nlohmann::json::parse(R"({"flat_regions": {"labels": [9, 17], "min_cells": 50}})"), "t.json");
  EXPECT_EQ(flat.flat_regions.labels, (std::vector<std::uint8_t>{9, 17}));
  EXPECT_EQ(flat.flat_regions.min_cells, 50);
  try {
    PipelineConfigFromJson(nlohmann::json::parse(R"({"label_consistency": {"labels": [6, 300]}})"), "t.json");
    FAIL() << "accepted label 300";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("label_consistency.labels holds 300"), std::string::npos) << e.what();
  }
}

TEST(PipelineConfig, ManyPairsMustBePositive) {
  PipelineConfig c;
  c.images = {"a.tif", "b.tif"};
  std::string why;
  EXPECT_TRUE(c.Check(&why)) << why;
  c.matching.many_pairs = 0;
  EXPECT_TRUE(test::CheckRefuses(c, "matching.many_pairs"));
  c.matching.many_pairs = 6;
  c.matching.uniqueness_percent_many_pairs = 101;
  EXPECT_TRUE(test::CheckRefuses(c, "uniqueness_percent_many_pairs"));
}

TEST(PipelineConfig, TheEffectiveConfigurationReadsBackToItself) {
  PipelineConfig c;
  c.fusion.label_fusion = LabelFusion::kMedianSample;
  c.fusion.ground_labels = {2, 9};
  c.fusion.height_from_label = false;
  c.fusion.canopy_labels = {5, 4};
  c.fusion.canopy_quantile = 0.9;
  c.label_consistency.labels = {6, 5};
  c.label_consistency.min_views = 3;
  c.flat_regions.min_cells = 99;
  c.matching.uniqueness_percent_many_pairs = 12;
  c.matching.many_pairs = 4;
  c.matching.p2_gamma = 3;
  const nlohmann::json j = PipelineConfigToJson(c);
  EXPECT_EQ(PipelineConfigToJson(PipelineConfigFromJson(j, "effective")), j);
}

// Every member of every option struct of a run is in its struct's field list (a member added to the
// struct alone would be neither read, written, checked nor documented).
TEST(FieldLists, HoldEveryMember) {
  EXPECT_EQ(FieldCount<SgmOptions>(), MemberCount<SgmOptions>());
  EXPECT_EQ(FieldCount<PairSelectionOptions>(), MemberCount<PairSelectionOptions>());
  EXPECT_EQ(FieldCount<TriangulationOptions>(), MemberCount<TriangulationOptions>());
  EXPECT_EQ(FieldCount<LabelConsistencyOptions>(), MemberCount<LabelConsistencyOptions>());
  EXPECT_EQ(FieldCount<FusionOptions>(), MemberCount<FusionOptions>());
  EXPECT_EQ(FieldCount<FlatRegionOptions>(), MemberCount<FlatRegionOptions>());
  EXPECT_EQ(FieldCount<PipelineConfig>(), MemberCount<PipelineConfig>());
  // The matching section: SgmOptions' fields but the four each job sets, then its own members.
  EXPECT_EQ(FieldCount<MatchingConfig>(), FieldCount<SgmOptions>() - 4 + MemberCount<MatchingConfig>() - 1);
  // The count itself: a struct of three members, one of them a section.
  struct Three {
    int a = 0;
    std::vector<int> b;
    SgmOptions c;
  };
  EXPECT_EQ(MemberCount<Three>(), 3u);
  EXPECT_EQ(MemberCount<SgmOptions>(), 29u);
}

}  // namespace
}  // namespace satstereo
