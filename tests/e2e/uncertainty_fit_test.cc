// The height uncertainty model refitted from the scenes docs/uncertainty.md names, and compared with
// the coefficients this build compiled in (docs/uncertainty_model.json): the file is what this fit
// gives. The scenes: the synthetic `small` city with seeds 1, 2 and 3 run as scripts/demo.sh runs it, the
// `tiny` one with seed 1 with all its pairs, and the ZY-3 dev blocks with default settings against their
// lidar points. With SATSTEREO_UNCERTAINTY_MODEL_OUT set, the refit is written there
// (scripts/fit_uncertainty.sh: the fit's command). Each ZY-3 block is also scored by a model fitted
// without it: the calibration on a block the fit did not see.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "satstereo/eval/uncertainty_fit.h"
#include "satstereo/geo/utm.h"
#include "test_support.h"
#include "zy3_blocks.h"

namespace satstereo {
namespace {

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? v : "";
}

// A synthetic scene generated and run through the CLI, scored against its truth DSM (eval dsm's
// protocol: registered, cropped to the run's AOI).
UncertaintyScene SynthScene(const test::TempDir& out, const std::string& preset, int seed,
                            const std::vector<std::string>& dsm_flags) {
  const std::string name = preset + std::to_string(seed);
  const std::string data = out.File(name + "_data"), run = out.File(name + "_run");
  const auto s = test::RunCli({"synth", "--out", data, "--preset", preset, "--seed", std::to_string(seed), "-q"});
  EXPECT_EQ(s.exit_code, 0) << s.err;
  std::ifstream manifest_file(data + "/manifest.json");
  const nlohmann::json manifest = nlohmann::json::parse(manifest_file);
  std::vector<std::string> args = {"dsm"};
  std::vector<std::string> labels;
  for (const auto& v : manifest["views"]) {
    args.push_back(data + "/" + v["image"].get<std::string>());
    labels.push_back(data + "/" + v["labels"].get<std::string>());
  }
  args.push_back("--labels");
  args.insert(args.end(), labels.begin(), labels.end());
  args.push_back("--aoi");
  for (const auto& c : manifest["scene"]["aoi_lonlat"]) args.push_back(std::to_string(c.get<double>()));
  args.insert(args.end(), dsm_flags.begin(), dsm_flags.end());
  args.insert(args.end(), {"--out", run, "-q"});
  const auto r = test::RunCli(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  DsmEvalOptions eval;
  eval.crop_to_dsm = true;
  UncertaintyScene scene;
  scene.name = "synth " + preset + " seed " + std::to_string(seed);
  scene.samples = SamplesAgainstTruthDsm(run, data + "/gt/dsm.tif", eval);
  return scene;
}

// A ZY-3 block with default settings against its lidar points (the e2e/zy3 protocol: no
// registration, the run's cell under each point).
UncertaintyScene Zy3Scene(const test::TempDir& out, const std::string& root, const std::string& block) {
  const std::string run = out.File(block);
  const BlockRun r = RunBlock(root, block, {}, run);
  const std::string crs = r.report["crs"].get<std::string>();
  const UtmZone zone = UtmZoneFromEpsg(std::stoi(crs.substr(5)));
  const RunCells cells(run);
  UncertaintyScene scene;
  scene.name = "ZY-3 " + block;
  for (const TruthPoint& t : TruthPoints(root, block, zone)) {
    UncertaintySample s;
    const float h = cells.At(t.ground.easting_m, t.ground.northing_m, &s);
    if (std::isnan(h)) continue;
    s.abs_error_m = static_cast<float>(std::abs(h - t.height_m));
    scene.samples.push_back(s);
  }
  return scene;
}

UncertaintyCalibration CalibrationOf(const HeightUncertaintyModel& model, const UncertaintyScene& scene) {
  std::vector<UncertaintySample> samples = scene.samples;
  ApplyModel(model, &samples);
  return CalibrateUncertainty(std::move(samples));
}

TEST(UncertaintyFit, RefitGivesTheCompiledModel) {
  SATSTEREO_DATA_OR_SKIP(root, "whu_tlc_dev");
  test::TempDir out;
  std::vector<UncertaintyScene> scenes;
  for (const int seed : {1, 2, 3}) {
    scenes.push_back(SynthScene(out, "small", seed, {"--max-pairs", "6", "--fill-holes"}));
  }
  scenes.push_back(SynthScene(out, "tiny", 1, {"--fill-holes"}));
  for (const char* block : kZy3Blocks) scenes.push_back(Zy3Scene(out, root, block));
  for (const UncertaintyScene& s : scenes) ASSERT_GT(s.samples.size(), 10000u) << s.name;

  HeightUncertaintyModel refit = FitHeightUncertainty(scenes);
  refit.commit = Env("SATSTEREO_UNCERTAINTY_COMMIT");
  refit.command = "scripts/fit_uncertainty.sh";
  if (const std::string path = Env("SATSTEREO_UNCERTAINTY_MODEL_OUT"); !path.empty()) {
    std::ofstream(path) << HeightUncertaintyModelJson(refit, scenes);
    std::printf("wrote %s\n", path.c_str());
  }
  for (const UncertaintyScene& s : scenes) {
    const UncertaintyCalibration c = CalibrationOf(refit, s);
    std::printf(
        "%-28s %8lld samples: %.1f %% within the 68 %% bound, %.1f %% within the 90 %% bound, median |dZ| "
        "%.3f m\n",
        s.name.c_str(), static_cast<long long>(c.cells), 100 * c.within68, 100 * c.within90, c.median_abs_error_m);
  }

  // The compiled-in model is this fit (the file rounds to 1e-6).
  const HeightUncertaintyModel& compiled = HeightUncertaintyModel::Fitted();
  for (int k = 0; k < kUncertaintyFeatures; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    EXPECT_NEAR(refit.bound68[i], compiled.bound68[i], 1e-3) << kUncertaintyFeatureNames[i];
    EXPECT_NEAR(refit.bound90[i], compiled.bound90[i], 1e-3) << kUncertaintyFeatureNames[i];
  }
  std::vector<std::string> names;
  for (const UncertaintyScene& s : scenes) names.push_back(s.name);
  EXPECT_EQ(compiled.fitted_on, names);

  // Each ZY-3 block by a model fitted without it.
  for (std::size_t left_out = scenes.size() - kZy3Blocks.size(); left_out < scenes.size(); ++left_out) {
    std::vector<UncertaintyScene> others;
    for (std::size_t k = 0; k < scenes.size(); ++k) {
      if (k != left_out) others.push_back(scenes[k]);
    }
    const UncertaintyCalibration c = CalibrationOf(FitHeightUncertainty(others), scenes[left_out]);
    std::printf("%s by a model fitted without it: %.1f %% within the 68 %% bound, %.1f %% within the 90 %% bound\n",
                scenes[left_out].name.c_str(), 100 * c.within68, 100 * c.within90);
    for (const ReliabilityBin& b : c.deciles) {
      std::printf("  bound68 %.3f m observed %.3f m, bound90 %.3f m observed %.3f m\n", b.predicted68_m, b.observed68_m,
                  b.predicted90_m, b.observed90_m);
    }
  }
}

}  // namespace
}  // namespace satstereo
