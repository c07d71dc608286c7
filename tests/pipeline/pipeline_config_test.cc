// The pipeline's JSON configuration: a partial block keeps the pipeline's own defaults for the keys it
// leaves out, unknown keys are named, and the effective configuration reads back to itself.

#include "satstereo/pipeline/pipeline_config.h"

#include <gtest/gtest.h>

#include <string>

#include "satstereo/core/error.h"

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

TEST(PipelineConfig, UnknownKeysAreNamed) {
  try {
    PipelineConfigFromJson(nlohmann::json::parse(R"({"fusion": {"min_point": 3}})"), "t.json");
    FAIL() << "accepted an unknown key";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kInvalidInput);
    EXPECT_NE(std::string(e.what()).find("min_point"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t.json"), std::string::npos) << e.what();
  }
}

TEST(PipelineConfig, TheEffectiveConfigurationReadsBackToItself) {
  PipelineConfig c;
  c.fusion.label_fusion = LabelFusion::kMedianSample;
  c.matching.p2_gamma = 3;
  const nlohmann::json j = PipelineConfigToJson(c);
  EXPECT_EQ(PipelineConfigToJson(PipelineConfigFromJson(j, "effective")), j);
}

}  // namespace
}  // namespace satstereo
