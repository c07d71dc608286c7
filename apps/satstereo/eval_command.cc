// satstereo eval stereo --disparity D --gt GT [--labels L --gt-labels GL] [--mask M] [--strict] [--json]
// satstereo eval dsm --dsm D --gt GT [--labels L --gt-labels GL] [--visibility MANIFEST [--pairs-of REPORT]]
//                    [--no-register] [--max-shift M] [--json]
//                    [--site MANIFEST]
// satstereo eval losses --run RUN --scene MANIFEST [--threshold T] [--json]
// satstereo eval uncertainty --run RUN --gt GT [--no-register] [--crop-to-dsm] [--json]

#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.h"
#include "command.h"
#include "command_group.h"
#include "option_flags.h"
#include "satstereo/core/error.h"
#include "satstereo/core/label_codes.h"
#include "satstereo/eval/construction_site.h"
#include "satstereo/eval/dsm_metrics.h"
#include "satstereo/eval/loss_budget.h"
#include "satstereo/eval/report_json.h"
#include "satstereo/eval/stereo_metrics.h"
#include "satstereo/eval/uncertainty_calibration.h"
#include "satstereo/eval/visibility_maps.h"
#include "satstereo/io/options_json.h"
#include "satstereo/io/raster_dataset.h"

namespace satstereo::cli {

namespace {

// A visibility set's share of the truth cells; 0 where it was not measured.
double ShareOf(const std::optional<VisibleShare>& v) { return v ? v->share : 0.0; }

// What both evaluations take: the estimate and its ground truth, the two label maps (both or
// neither) and the report folder.
struct EvaluationFiles {
  std::string estimate, truth, labels, truth_labels, report;
  // `flag` names the estimate ("--disparity"); `what` is what the labels are of.
  void Add(CLI::App* c, const char* flag, const std::string& estimate_help, const std::string& truth_help,
           const std::string& what, const std::string& unit) {
    c->add_option(flag, estimate, estimate_help)->required()->check(kInputFile);
    c->add_option("--gt", truth, truth_help)->required()->check(kInputFile);
    c->add_option("--labels", labels, "Predicted labels of the " + what + " (UInt8, US3D codes)")->check(kInputFile);
    c->add_option("--gt-labels", truth_labels, "Ground-truth labels")->check(kInputFile);
    c->add_option("--report", report,
                  "Also write metrics.json, metrics.csv, error.tif, error_rgb.tif, error.png (0 - 5 " + unit +
                      ") and confusion.png here");
  }
  void Check() const {
    if (labels.empty() != truth_labels.empty()) {
      throw CLI::ValidationError("--labels", "give --labels and --gt-labels together");
    }
  }
};

class EvalStereoCommand : public LeafCommand {
 public:
  EvalStereoCommand()
      : LeafCommand("stereo",
                    "Score a disparity map: EPE, D1, bad-pixel rates, IoU and the combined IoU of DFC2019 Track 2") {}

  void AddOptions(CLI::App* c) override {
    files_.Add(c, "--disparity", "Disparity to score (Float32, NaN = no estimate)",
               "Ground-truth disparity (NaN, <= -999 or the raster's nodata = none)", "disparity's left image", "px");
    c->add_option("--mask", mask_, "Pixels to score: non-zero (e.g. non-occluded)")->check(kInputFile);
    c->add_option("--class", class_, "Score only the pixels whose ground-truth label is this code (needs --gt-labels)")
        ->check(CLI::Range(0, 255));
    AddOptionFlags(c, &options_, [](const char* key) {
      return std::strcmp(key, "classes") != 0 && std::strcmp(key, "ground_truth_nodata") != 0;  // the raster's
    });
    c->callback([this] {
      files_.Check();
      if (class_ >= 0 && files_.truth_labels.empty()) {
        throw CLI::ValidationError("--class", "--class needs --gt-labels");
      }
    });
  }

  void Execute() override {
    const RasterDataset gt_file(files_.truth);
    const Image<float> gt = gt_file.ReadAs<float>(1, PixelWindow{0, 0, gt_file.width(), gt_file.height()});
    if (gt_file.nodata() && std::isfinite(*gt_file.nodata()))
      options_.ground_truth_nodata = static_cast<float>(*gt_file.nodata());
    const RasterDataset d_file(files_.estimate);
    const Image<float> d = d_file.ReadAs<float>(1, PixelWindow{0, 0, d_file.width(), d_file.height()});
    Image<std::uint8_t> mask, labels, gt_labels;
    if (!mask_.empty()) mask = RasterDataset(mask_).Read<std::uint8_t>();
    if (!files_.labels.empty()) {
      labels = RasterDataset(files_.labels).Read<std::uint8_t>();
      gt_labels = RasterDataset(files_.truth_labels).Read<std::uint8_t>();
    }
    if (class_ >= 0) {  // the class mask, combined with --mask
      if (mask.empty()) mask = Image<std::uint8_t>(gt_labels.width(), gt_labels.height(), 1);
      if (mask.width() != gt_labels.width() || mask.height() != gt_labels.height()) {
        throw Error(ErrorCategory::kInvalidInput, "eval stereo: the mask and the ground-truth labels differ in size");
      }
      for (int y = 0; y < mask.height(); ++y)
        for (int x = 0; x < mask.width(); ++x) mask(x, y) = mask(x, y) != 0 && gt_labels(x, y) == class_;
    }
    Image<float> abs_error;
    const StereoMetrics m = EvaluateStereo(d.view(), gt.view(), mask.view(), labels.view(), gt_labels.view(), options_,
                                           files_.report.empty() ? nullptr : &abs_error);
    const nlohmann::json j = RecordToJson(m);
    if (!files_.report.empty()) {
      ReportMaps maps;
      maps.abs_error = abs_error.view();
      maps.scale = 5;
      maps.unit = "px";
      maps.classes = options_.classes;
      maps.confusion = m.confusion;
      WriteEvaluationReport(files_.report, j, maps);
    }
    if (common_.json) {
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("%s against %s: %lld pixels with ground truth, %.2f%% estimated\n", files_.estimate.c_str(),
                files_.truth.c_str(), static_cast<long long>(m.evaluated_pixels), 100 * m.coverage);
    std::printf("  EPE %.3f px, D1 %.2f%% (>= 3 px: %.2f%%)\n", m.epe_px, 100 * m.d1, 100 * m.d1_at_least);
    for (const auto& [t, rate] : m.bad) std::printf("  bad > %g px: %.2f%%\n", t, 100 * rate);
    if (m.has_labels)
      std::printf("  mIoU %.4f, combined mIoU %.4f%s\n", m.miou, m.combined_miou, options_.strict ? " (strict)" : "");
  }

 private:
  std::string mask_;
  EvaluationFiles files_;
  int class_ = -1;
  StereoEvalOptions options_;
};

class EvalDsmCommand : public LeafCommand {
 public:
  EvalDsmCommand()
      : LeafCommand(
            "dsm",
            "Score a DSM against a ground-truth DSM after a 3-D translation registration (IARPA MVS3DM, DFC2019)") {}

  void AddOptions(CLI::App* c) override {
    files_.Add(c, "--dsm", "DSM to score (any CRS and resolution: reprojected onto the ground truth's grid)",
               "Ground-truth DSM (its grid is the evaluation grid)", "DSM", "m");
    c->add_option("--visibility", visibility_,
                  "A synthetic scene's manifest.json (satstereo synth): also score against its visibility bound, the "
                  "truth cells both views of a pair see and those two views see")
        ->check(kInputFile);
    c->add_option("--pairs-of", run_report_,
                  "The run's report.json: the bound counts its selected pairs (default: every pair of views)")
        ->check(kInputFile);
    c->add_option("--site", site_,
                  "A synthetic scene's manifest.json: also score its construction site alone (the truth is the "
                  "finished building; the views before its date saw the bare ground)")
        ->check(kInputFile);
    AddOptionFlags(c, &options_, [](const char* key) { return std::strcmp(key, "classes") != 0; });
    c->callback([this] {
      files_.Check();
      if (!run_report_.empty() && visibility_.empty()) {
        throw CLI::ValidationError("--pairs-of", "needs --visibility (the scene whose views the pairs are)");
      }
    });
  }

  void Execute() override {
    Image<float> abs_error;
    ReportMaps maps;
    VisibilityMaps visibility;
    DsmVisibility seen;
    if (!visibility_.empty()) {
      visibility = ReadVisibilityMaps(visibility_, run_report_);
      seen = visibility.view();
    }
    const DsmMetrics m = EvaluateDsmFiles(files_.estimate, files_.truth, options_, files_.labels, files_.truth_labels,
                                          files_.report.empty() ? nullptr : &abs_error, &maps.geotransform, &maps.crs,
                                          visibility_.empty() ? nullptr : &seen);
    const DsmRegistration& r = m.registration;
    nlohmann::json j = RecordToJson(m);
    std::optional<RegionScore> site;
    if (!site_.empty()) {
      site = ScoreConstructionSite(files_.estimate, files_.truth, options_, ReadConstructionSite(site_));
      j["construction_site"] = RecordToJson(*site);
    }
    if (!files_.report.empty()) {
      maps.abs_error = abs_error.view();
      maps.scale = 5;
      maps.unit = "m";
      maps.georeferenced = true;
      maps.classes = options_.classes;
      maps.confusion = m.confusion;
      WriteEvaluationReport(files_.report, j, maps);
    }
    if (common_.json) {
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("%s against %s: %lld cells compared\n", files_.estimate.c_str(), files_.truth.c_str(),
                static_cast<long long>(m.both_cells));
    if (r.applied) {
      std::printf("  registration  dx %.2f m, dy %.2f m (%.2f, %.2f cells), dz %.3f m\n", r.dx_m, r.dy_m, r.dx_px,
                  r.dy_px, r.dz_m);
    }
    std::printf("  median |dZ| %.3f m, RMSE %.3f m, NMAD %.3f m, Z68 %.3f m, Z90 %.3f m\n", m.median_abs_dz_m, m.rmse_m,
                m.nmad_m, m.z68_m, m.z90_m);
    std::printf("  completeness %.2f%%, correctness %.2f%% (< %.2f m)\n", 100 * m.completeness, 100 * m.correctness,
                options_.threshold_m);
    if (m.has_labels) std::printf("  mIoU %.4f, combined mIoU %.4f\n", m.miou, m.combined_miou);
    if (m.seen_by_pair) {
      std::printf("  visibility bound (%zu pairs of %zu views)\n", visibility.pairs.size(), visibility.views.size());
    }
    if (m.has_labels || m.seen_by_pair) PrintClassTable(m);
    if (site) {
      std::printf("  construction site: %lld truth cells, median |dZ| %.3f m, RMSE %.3f m, completeness %.2f%%\n",
                  static_cast<long long>(site->truth_cells), site->median_abs_dz_m, site->rmse_m,
                  100 * site->completeness);
    }
  }

 private:
  // Per class (and all): completeness, median |dZ|, and with the visibility the bound's shares and the
  // completeness within them.
  void PrintClassTable(const DsmMetrics& m) const {
    std::printf("  %-15s %9s %8s %8s", "class", "cells", "complete", "med|dZ|");
    if (m.seen_by_pair) std::printf(" %8s %8s %8s %8s", "by_pair", "in_pair", "by_two", "in_two");
    if (m.sunlit_by_pair) std::printf(" %8s %8s", "lit_pair", "in_lit");
    std::printf("\n");
    // `s`: the metrics or one class's score (the same members).
    const auto row = [&m](const char* name, const auto& s) {
      std::printf("  %-15s %9lld %7.2f%% %7.3fm", name, static_cast<long long>(s.truth_cells), 100 * s.completeness,
                  s.median_abs_dz_m);
      const auto shares = [](const std::optional<VisibleShare>& v) {
        std::printf(" %7.2f%% %7.2f%%", 100 * ShareOf(v), 100 * (v ? v->completeness : 0.0));
      };
      if (m.seen_by_pair) {
        shares(s.seen_by_pair);
        shares(s.seen_by_two);
      }
      if (m.sunlit_by_pair) shares(s.sunlit_by_pair);
      std::printf("\n");
    };
    row("all", m);
    for (const auto& [code, s] : m.per_class) {
      const char* name = LabelName(code);
      const std::string text = name != nullptr ? name : std::to_string(code);
      row(text.c_str(), s);
    }
  }

  EvaluationFiles files_;
  std::string visibility_, run_report_, site_;
  DsmEvalOptions options_;
};

// How well a run's uncertainty.tif predicts its errors against a truth DSM.
class EvalUncertaintyCommand : public LeafCommand {
 public:
  EvalUncertaintyCommand()
      : LeafCommand("uncertainty",
                    "Calibration of a run's uncertainty.tif against a ground-truth DSM (eval dsm's registration): the "
                    "share of cells within their 68 % and 90 % bounds, and the reliability diagram per decile") {}

  void AddOptions(CLI::App* c) override {
    c->add_option("--run", run_, "The run's folder (dsm.tif, uncertainty.tif, count.tif, spread.tif, ...)")
        ->required()
        ->check(CLI::ExistingDirectory);
    c->add_option("--gt", truth_, "Ground-truth DSM (its grid is the evaluation grid)")->required()->check(kInputFile);
    c->add_flag("!--no-register", register_, "Score without the registration");
    c->add_flag("--crop-to-dsm", crop_to_dsm_, "Score only the truth cells inside the run's DSM extent");
  }

  void Execute() override {
    DsmEvalOptions options;
    options.register_dsm = register_;
    options.crop_to_dsm = crop_to_dsm_;
    const UncertaintyCalibration cal = CalibrateUncertainty(SamplesAgainstTruthDsm(run_, truth_, options));
    if (common_.json) {
      std::cout << RecordToJson(cal).dump(2) << "\n";
      return;
    }
    std::printf("%s against %s: %lld cells, median |dZ| %.3f m\n", run_.c_str(), truth_.c_str(),
                static_cast<long long>(cal.cells), cal.median_abs_error_m);
    std::printf("  within the 68 %% bound %.2f%%, within the 90 %% bound %.2f%%\n", 100 * cal.within68,
                100 * cal.within90);
    std::printf("  %-7s %12s %12s %12s %12s\n", "decile", "bound68 (m)", "observed68", "bound90 (m)", "observed90");
    for (std::size_t d = 0; d < cal.deciles.size(); ++d) {
      const ReliabilityBin& b = cal.deciles[d];
      std::printf("  %-7zu %12.3f %12.3f %12.3f %12.3f\n", d + 1, b.predicted68_m, b.observed68_m, b.predicted90_m,
                  b.observed90_m);
    }
  }

 private:
  std::string run_, truth_;
  bool register_ = true, crop_to_dsm_ = false;
};

// The loss budget of a run on a synthetic scene: where each truth cell the DSM misses was lost.
class EvalLossesCommand : public LeafCommand {
 public:
  EvalLossesCommand()
      : LeafCommand(
            "losses",
            "The loss budget of a run on a synthetic scene: for each truth cell the DSM misses or gets wrong, the step "
            "that lost it (no pair saw it, which filter rejected it, matched wrong, dropped, fused wrong), per class") {
  }

  void AddOptions(CLI::App* c) override {
    c->add_option("--run", run_, "The run's folder, run with --diagnostics")->required()->check(CLI::ExistingDirectory);
    c->add_option("--scene", scene_, "The scene's manifest.json (satstereo synth)")->required()->check(kInputFile);
    c->add_option("--threshold", threshold_m_, "A cell is measured within this height error (m)")
        ->check(CLI::PositiveNumber);
  }

  void Execute() override {
    LossBudgetOptions options;
    options.eval.crop_to_dsm = true;  // the run's AOI
    options.eval.threshold_m = threshold_m_;
    const LossBudget b = ComputeLossBudget(run_, scene_, options);
    if (common_.json) {
      std::cout << LossBudgetToJson(b).dump(2) << "\n";
      return;
    }
    std::vector<std::uint8_t> classes;
    for (const std::uint8_t c : options.eval.classes) {
      if (b.class_cells.count(c) != 0) classes.push_back(c);
    }
    std::printf("%s against %s: %lld truth cells, completeness %.2f%% (< %.2f m), %d jobs\n", run_.c_str(),
                scene_.c_str(), static_cast<long long>(b.cells), 100 * b.metrics.completeness, options.eval.threshold_m,
                b.jobs);
    if (b.jobs_without_diagnostics > 0) {
      std::printf("  %d jobs without diagnostics: their cells count as \"no job covers it\"\n",
                  b.jobs_without_diagnostics);
    }
    std::printf("  %-29s %8s", "% of the class's cells", "all");
    for (const std::uint8_t c : classes) {
      const char* name = LabelName(c);
      std::printf(" %9.9s", name != nullptr ? name : std::to_string(c).c_str());
    }
    std::printf("\n");
    for (int k = 0; k < kLossSteps; ++k) {
      if (b.steps[static_cast<std::size_t>(k)] == 0) continue;
      std::printf(
          "  %-29s %7.2f%%", LossStepName(static_cast<LossStep>(k)),
          100.0 * static_cast<double>(b.steps[static_cast<std::size_t>(k)]) / std::max<std::int64_t>(b.cells, 1));
      for (const std::uint8_t c : classes) {
        std::printf(" %8.2f%%", 100.0 * static_cast<double>(b.class_steps.at(c)[static_cast<std::size_t>(k)]) /
                                    std::max<std::int64_t>(b.class_cells.at(c), 1));
      }
      std::printf("\n");
    }
    const auto share = [](std::int64_t part, std::int64_t whole) {
      return 100.0 * static_cast<double>(part) / static_cast<double>(std::max<std::int64_t>(whole, 1));
    };
    std::printf("  %-29s %7.2f%%", "a pair matched it right", share(CellsSomePairGotRight(b.steps), b.cells));
    for (const std::uint8_t c : classes) {
      std::printf(" %8.2f%%", share(CellsSomePairGotRight(b.class_steps.at(c)), b.class_cells.at(c)));
    }
    std::printf("\n");
    const auto bound = [&](const char* name, std::optional<VisibleShare> DsmClassScore::*member,
                           const std::optional<VisibleShare>& all) {
      std::printf("  %-29s %7.2f%%", name, 100 * ShareOf(all));
      for (const std::uint8_t c : classes) {
        const auto it = b.metrics.per_class.find(c);
        std::printf(" %8.2f%%", it != b.metrics.per_class.end() ? 100 * ShareOf(it->second.*member) : 0.0);
      }
      std::printf("\n");
    };
    bound("visibility bound (a pair)", &DsmClassScore::seen_by_pair, b.metrics.seen_by_pair);
    if (b.metrics.sunlit_by_pair) {
      bound("  of it sunlit in both views", &DsmClassScore::sunlit_by_pair, b.metrics.sunlit_by_pair);
    }
    std::printf("  per pair, right / wrong of the cells it sees\n");
    for (const PairLosses& p : b.pairs) {
      char name[32];
      std::snprintf(name, sizeof(name), "images %d - %d", p.images[0], p.images[1]);
      const auto cell = [](const PairTally& t) {
        const double n = static_cast<double>(std::max<std::int64_t>(t.seen, 1));
        std::printf(" %4.0f/%3.0f%%", 100 * t.right / n, 100 * t.wrong / n);
      };
      std::printf("  %-29s", name);
      cell(p.all);
      for (const std::uint8_t c : classes) {
        const auto it = p.per_class.find(c);
        cell(it != p.per_class.end() ? it->second : PairTally{});
      }
      std::printf("\n");
    }
  }

 private:
  std::string run_, scene_;
  double threshold_m_ = 1.0;
};

}  // namespace

std::unique_ptr<Command> MakeEvalCommand() {
  std::vector<std::unique_ptr<Command>> children;
  children.push_back(std::make_unique<EvalStereoCommand>());
  children.push_back(std::make_unique<EvalDsmCommand>());
  children.push_back(std::make_unique<EvalLossesCommand>());
  children.push_back(std::make_unique<EvalUncertaintyCommand>());
  return MakeCommandGroup(
      "eval",
      "Evaluation as the benchmarks define it: stereo (disparity) and dsm; a run's losses on a synthetic scene, and "
      "the calibration of its uncertainty",
      std::move(children));
}

}  // namespace satstereo::cli
