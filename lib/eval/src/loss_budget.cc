#include "satstereo/eval/loss_budget.h"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "satstereo/core/error.h"
#include "satstereo/core/pixel_fate.h"
#include "satstereo/eval/visibility_maps.h"
#include "satstereo/geo/projected_crs.h"
#include "satstereo/io/json_file.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/raster_warp.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rectify/rectification_json.h"

namespace satstereo {

namespace fs = std::filesystem;

namespace {

// What one pair did with one truth cell.
enum PairOutcome : std::uint8_t {
  kUnseen = 0,      // one of its views does not see the cell
  kSeenNoJob = 1,   // seen; no job's diagnostics cover it
  kWrongHigh = 2,   // a disparity, wrong: the height it gives is too high
  kRightPoint = 3,  // a right disparity that became a point (of this tile or another's)
  kRightTriangulation = 4,
  kRightLabelCheck = 5,
  kWrongLow = 6,   // a disparity, wrong: too low
  kRejected = 16,  // + the PixelFate of a pixel without a disparity (kNotMatched ... kMedian)
};

Image<float> ReadFloat(const std::string& path) {
  const RasterDataset file(path);
  return file.ReadAs<float>(1, PixelWindow{0, 0, file.width(), file.height()});
}

// A pair's rectified left pixel (u, v) of a ground point and the disparity u - u_right there.
struct RectifiedPoint {
  double u = 0, v = 0, d = 0;
};

LossStep RejectionStep(int fate) {
  switch (static_cast<PixelFate>(fate)) {
    case PixelFate::kLeftRight: return LossStep::kRejectedLeftRight;
    case PixelFate::kNotUnique: return LossStep::kRejectedUnique;
    case PixelFate::kRangeEnd: return LossStep::kRejectedRangeEnd;
    case PixelFate::kNoRange: return LossStep::kRejectedNoRange;
    case PixelFate::kSpeckle: return LossStep::kRejectedSpeckle;
    case PixelFate::kMedian: return LossStep::kRejectedMedian;
    default: break;
  }
  return LossStep::kNotMatched;
}

}  // namespace

const char* LossStepName(LossStep step) {
  static const char* const kNames[kLossSteps] = {"measured",
                                                 "no pair saw it",
                                                 "no job covers it",
                                                 "fused: hole filling",
                                                 "fused: flat-region levelling",
                                                 "fused: outvoted",
                                                 "dropped: triangulation",
                                                 "dropped: label check",
                                                 "matched wrong: too low",
                                                 "matched wrong: too high",
                                                 "rejected: left-right",
                                                 "rejected: uniqueness",
                                                 "rejected: range end",
                                                 "rejected: no range",
                                                 "rejected: speckle",
                                                 "rejected: median",
                                                 "not matched (masked)"};
  const int i = static_cast<int>(step);
  return i < kLossSteps ? kNames[i] : nullptr;
}

std::int64_t CellsSomePairGotRight(const std::vector<std::int64_t>& steps) {
  std::int64_t cells = 0;
  for (const LossStep step :
       {LossStep::kMeasured, LossStep::kFusionFilled, LossStep::kFusionLevelled, LossStep::kFusionOutvoted,
        LossStep::kDroppedTriangulation, LossStep::kDroppedLabelCheck}) {
    const auto k = static_cast<std::size_t>(step);
    if (k < steps.size()) cells += steps[k];
  }
  return cells;
}

namespace {

// What tracing a job's cells needs: the truth on its grid, the run's images' RPCs, the registration.
struct TraceContext {
  const Image<float>* truth = nullptr;
  std::array<double, 6> gt{};  // the truth's geotransform
  ProjectedCrs projection;
  const std::vector<RpcModel>* rpcs = nullptr;  // by the run's image index
  double dx = 0, dy = 0, dz = 0;                // the registration's move of the DSM onto the truth
  double threshold_m = 0;
  int pairs = 0;
};

// Each pair's outcome at each cell, before the jobs: unseen unless both its views see the cell.
std::vector<std::uint8_t> SeenOutcomes(const VisibilityMaps& visibility, const std::vector<int>& view_of_image,
                                       const std::vector<std::array<int, 2>>& pair_images, int width, int height) {
  const int pairs = static_cast<int>(pair_images.size());
  const std::size_t cells = static_cast<std::size_t>(width) * height;
  std::vector<std::uint8_t> outcome(cells * static_cast<std::size_t>(std::max(pairs, 1)), kUnseen);
  const std::vector<Image<std::uint8_t>>& view_seen = visibility.seen_by_view;
  for (std::size_t i = 0; i < cells; ++i) {
    const int x = static_cast<int>(i % width), y = static_cast<int>(i / width);
    for (int p = 0; p < pairs; ++p) {
      const auto [a, b] = pair_images[static_cast<std::size_t>(p)];
      if (a < 0) continue;
      const auto& sa = view_seen[static_cast<std::size_t>(view_of_image[static_cast<std::size_t>(a)])];
      const auto& sb = view_seen[static_cast<std::size_t>(view_of_image[static_cast<std::size_t>(b)])];
      if (sa(x, y) != 0 && sb(x, y) != 0) outcome[i * pairs + p] = kSeenNoJob;
    }
  }
  return outcome;
}

// The outcomes of a job (plan.json's entry, its folder with diagnostics) at the truth cells of its
// core box, each followed through its rectification to the pixel it matched.
void TraceJob(const nlohmann::json& j, const fs::path& folder, const TraceContext& c,
              std::vector<std::uint8_t>* outcome) {
  const std::string rect_path = (folder / "rectification.json").string();
  const Rectification rect = RectificationFromJson(ReadJsonFile(rect_path), rect_path);
  const RasterDataset fate_file((folder / "fate.tif").string());
  const Image<std::uint8_t> fate = fate_file.Read<std::uint8_t>();
  const Image<float> disparity = ReadFloat((folder / "disparity.tif").string());
  const int p = j.at("pair").get<int>();
  const RpcModel& left = (*c.rpcs)[j.at("images").at(0).get<std::size_t>()];
  const RpcModel& right = (*c.rpcs)[j.at("images").at(1).get<std::size_t>()];
  const std::array<double, 4> core = j.at("map").get<std::array<double, 4>>();
  const Image<float>& truth = *c.truth;
  const int width = truth.width(), height = truth.height(), pairs = c.pairs;
#pragma omp parallel for schedule(dynamic, 16)
  for (int y = 0; y < height; ++y) {
    const double n_run = c.gt[3] + (y + 0.5) * c.gt[5] - c.dy;
    if (!(n_run >= core[1] && n_run < core[3])) continue;
    for (int x = 0; x < width; ++x) {
      const double e_run = c.gt[0] + (x + 0.5) * c.gt[1] - c.dx;
      if (!(e_run >= core[0] && e_run < core[2])) continue;
      const std::size_t i = static_cast<std::size_t>(y) * width + x;
      std::uint8_t& o = (*outcome)[i * pairs + p];
      if (o == kUnseen || !std::isfinite(truth(x, y))) continue;
      double lon = 0, lat = 0;
      c.projection.Inverse({e_run, n_run}, &lon, &lat);
      // The true disparity, and its change for the threshold's height.
      const auto rectified = [&](double h) {
        const ImagePoint l = left.Project(lon, lat, h), r = right.Project(lon, lat, h);
        const Eigen::Vector3d lu = rect.left_map * Eigen::Vector3d(l.col, l.row, 1);
        const Eigen::Vector3d ru = rect.right_map * Eigen::Vector3d(r.col, r.row, 1);
        return RectifiedPoint{lu.x(), lu.y(), lu.x() - ru.x()};
      };
      const double h = truth(x, y) + c.dz;
      const RectifiedPoint p0 = rectified(h);
      const double d = p0.d, d1 = rectified(h + c.threshold_m).d;
      const int iu = static_cast<int>(std::lround(p0.u)), iv = static_cast<int>(std::lround(p0.v));
      if (iu < 0 || iv < 0 || iu >= fate.width() || iv >= fate.height()) {
        o = kRejected + static_cast<int>(PixelFate::kNotMatched);
        continue;
      }
      const int f = fate(iu, iv);
      if (f < static_cast<int>(PixelFate::kMatched)) {
        o = static_cast<std::uint8_t>(kRejected + f);
        continue;
      }
      const bool right_match = std::abs(disparity(iu, iv) - d) <= std::abs(d1 - d);
      if (!right_match) {
        // The height error has the sign of the disparity error over the disparity's change per metre.
        o = (disparity(iu, iv) - d) * (d1 - d) > 0 ? kWrongHigh : kWrongLow;
      } else if (f == static_cast<int>(PixelFate::kLabelCheck)) {
        o = kRightLabelCheck;
      } else if (f == static_cast<int>(PixelFate::kTriangulation) || f == static_cast<int>(PixelFate::kMatched)) {
        o = kRightTriangulation;
      } else {
        o = kRightPoint;  // kPoint, kOtherTile
      }
    }
  }
}

// The step that lost a cell the DSM misses: from the pairs' outcomes there (count: kSeenNoJob ...
// kWrongLow; rejected: per PixelFate), the first that applies.
LossStep StepOfCell(bool any_seen, const int (&count)[8], const int (&rejected)[kPixelFates], bool filled, bool flat) {
  const int most_rejected = static_cast<int>(std::max_element(rejected, rejected + kPixelFates) - rejected);
  if (!any_seen) return LossStep::kNoPairSaw;
  if (count[kRightPoint] > 0) {
    return filled ? LossStep::kFusionFilled : flat ? LossStep::kFusionLevelled : LossStep::kFusionOutvoted;
  }
  if (count[kRightTriangulation] > 0) return LossStep::kDroppedTriangulation;
  if (count[kRightLabelCheck] > 0) return LossStep::kDroppedLabelCheck;
  if (count[kWrongHigh] + count[kWrongLow] > 0) {
    return count[kWrongLow] >= count[kWrongHigh] ? LossStep::kMatchedTooLow : LossStep::kMatchedTooHigh;
  }
  if (rejected[most_rejected] > 0) return RejectionStep(most_rejected);  // first of a tie
  return LossStep::kNoJob;
}

// The pairs' outcomes at one cell, counted: by outcome (kSeenNoJob ... kWrongLow) and by the
// PixelFate of a rejection.
struct CellOutcomes {
  int count[8] = {};
  int rejected[kPixelFates] = {};
  bool any_seen = false;
};

// One cell's outcomes (one per pair) into each pair's tally, overall and for the cell's class.
void TallyCell(const std::uint8_t* outcomes, std::uint8_t label, LossBudget* budget, CellOutcomes* cell) {
  const int pairs = static_cast<int>(budget->pairs.size());
  for (int p = 0; p < pairs; ++p) {
    const std::uint8_t o = outcomes[p];
    if (o == kUnseen) continue;
    cell->any_seen = true;
    if (o >= kRejected) {
      ++cell->rejected[o - kRejected];
    } else {
      ++cell->count[o];
    }
    PairLosses& pl = budget->pairs[static_cast<std::size_t>(p)];
    for (PairTally* t : {&pl.all, &pl.per_class[label]}) {
      ++t->seen;
      t->right += o == kRightPoint || o == kRightTriangulation || o == kRightLabelCheck;
      t->wrong += o == kWrongHigh || o == kWrongLow;
      t->rejected += o >= kRejected;
    }
  }
}

}  // namespace

LossBudget ComputeLossBudget(const std::string& run, const std::string& manifest, const LossBudgetOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path run_dir(run), scene_dir = fs::path(manifest).parent_path();
  const nlohmann::json scene = ReadJsonFile(manifest);
  const nlohmann::json plan = ReadJsonFile((run_dir / "plan.json").string());
  if (!scene.contains("views") || !scene.contains("ground_truth") || !scene.contains("scene")) {
    throw Error(ErrorCategory::kInvalidInput, manifest + ": not a synth manifest");
  }
  if (!plan.contains("jobs") || !plan.contains("config")) {
    throw Error(ErrorCategory::kInvalidInput, (run_dir / "plan.json").string() + ": not a run's plan");
  }

  // The scene's visibility for the run's pairs; the run's images as the scene's views, and their RPCs.
  const nlohmann::json& views = scene["views"];
  const VisibilityMaps visibility = ReadVisibilityMaps(manifest, (run_dir / "report.json").string());
  std::vector<RpcModel> rpcs;
  std::vector<int> view_of_image;
  for (const std::string& spec : plan["config"].value("images", std::vector<std::string>{})) {
    const int v = visibility.ViewOfImage(spec);
    if (v < 0) throw Error(ErrorCategory::kInvalidInput, run + ": its image " + spec + " is not a view of " + manifest);
    view_of_image.push_back(v);
    rpcs.push_back(ReadImageRpc((scene_dir / views[static_cast<std::size_t>(v)]["image"].get<std::string>()).string()));
  }

  // The DSM against the truth, with the bound; the truth (NaN outside the run's DSM with crop_to_dsm)
  // and the run's rasters on the truth's grid.
  LossBudget budget;
  const std::string truth_path = (scene_dir / scene["ground_truth"]["dsm"].get<std::string>()).string();
  const std::string truth_labels_path = (scene_dir / scene["ground_truth"]["labels"].get<std::string>()).string();
  const std::string dsm_path = (run_dir / "dsm.tif").string(), labels_path = (run_dir / "labels.tif").string();
  const bool run_labels = fs::exists(labels_path);
  const DsmOnTruthGrid on_grid = ReadDsmOnTruthGrid(dsm_path, truth_path, options.eval, run_labels ? labels_path : "",
                                                    run_labels ? truth_labels_path : "");
  const DsmVisibility seen = visibility.view();
  Image<float> abs_error;
  budget.metrics = EvaluateDsmOnGrid(on_grid.dsm.view(), on_grid.truth.view(), on_grid.cell_m, options.eval,
                                     on_grid.labels.view(), on_grid.truth_labels.view(), &abs_error, &seen);
  const Image<float>& truth = on_grid.truth;
  // The truth's classes (the synthetic truth's labels lie on its grid).
  Image<std::uint8_t> read_labels;
  if (!run_labels) read_labels = RasterDataset(truth_labels_path).Read<std::uint8_t>();
  const ImageView<const std::uint8_t> truth_labels = run_labels ? on_grid.truth_labels.view() : read_labels.view();
  const int width = truth.width(), height = truth.height();
  const TargetGrid grid{width, height, on_grid.geotransform, on_grid.crs};
  const std::string filled_path = (run_dir / "filled.tif").string();
  const Image<float> filled = fs::exists(filled_path) ? WarpOntoGrid(filled_path, grid, "near") : Image<float>();
  const ImageView<const std::uint8_t> fused_labels = on_grid.labels.view();

  // Each pair's outcome at each cell: unseen unless both its views see the cell, then what each job did.
  const nlohmann::json& jobs = plan["jobs"];
  int pairs = 0;
  for (const nlohmann::json& j : jobs) pairs = std::max(pairs, j.at("pair").get<int>() + 1);
  std::vector<std::array<int, 2>> pair_images(static_cast<std::size_t>(pairs), {-1, -1});
  for (const nlohmann::json& j : jobs) {
    pair_images[j.at("pair").get<std::size_t>()] = {j.at("images").at(0).get<int>(), j.at("images").at(1).get<int>()};
  }
  std::vector<std::uint8_t> outcome = SeenOutcomes(visibility, view_of_image, pair_images, width, height);
  TraceContext context;
  context.truth = &truth;
  context.gt = on_grid.geotransform;
  context.projection = ProjectedCrs::FromEpsg(std::stoi(scene["scene"]["crs"].get<std::string>().substr(5)));
  context.rpcs = &rpcs;
  const DsmRegistration& shift = budget.metrics.registration;
  context.dx = shift.applied ? shift.dx_m : 0;
  context.dy = shift.applied ? shift.dy_m : 0;
  context.dz = shift.applied ? shift.dz_m : 0;
  context.threshold_m = options.eval.threshold_m;
  context.pairs = pairs;
  for (const nlohmann::json& j : jobs) {
    ++budget.jobs;
    const fs::path folder = run_dir / "jobs" / j.at("name").get<std::string>();
    if (!fs::exists(folder / "rectification.json") || !fs::exists(folder / "fate.tif")) {
      ++budget.jobs_without_diagnostics;
      continue;
    }
    TraceJob(j, folder, context, &outcome);
  }
  if (budget.jobs_without_diagnostics == budget.jobs) {
    throw Error(ErrorCategory::kInvalidInput,
                run + ": no job has diagnostics (run it with --diagnostics, or the config's \"diagnostics\": true)");
  }

  // The labels the run levels (PipelineConfig::flat_regions).
  std::vector<int> flat_labels;
  if (plan["config"].contains("flat_regions"))
    flat_labels = plan["config"]["flat_regions"].value("labels", flat_labels);
  // Each pair's tally over the scored cells, and each cell charged to the first step that lost it.
  budget.pairs.resize(static_cast<std::size_t>(pairs));
  for (int p = 0; p < pairs; ++p) {
    budget.pairs[static_cast<std::size_t>(p)].images = pair_images[static_cast<std::size_t>(p)];
  }
  budget.steps.assign(kLossSteps, 0);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (!std::isfinite(truth(x, y))) continue;  // no truth, or outside the run's DSM
      const std::size_t i = static_cast<std::size_t>(y) * width + x;
      const std::uint8_t label = truth_labels(x, y);
      CellOutcomes seen_here;
      TallyCell(&outcome[i * pairs], label, &budget, &seen_here);
      LossStep step = LossStep::kMeasured;
      if (!(abs_error(x, y) < options.eval.threshold_m)) {
        const bool flat = !fused_labels.empty() &&
                          std::find(flat_labels.begin(), flat_labels.end(), fused_labels(x, y)) != flat_labels.end();
        step = StepOfCell(seen_here.any_seen, seen_here.count, seen_here.rejected, !filled.empty() && filled(x, y) == 1,
                          flat);
      }
      ++budget.cells;
      ++budget.steps[static_cast<std::size_t>(step)];
      ++budget.class_cells[label];
      std::vector<std::int64_t>& c = budget.class_steps[label];
      if (c.empty()) c.assign(kLossSteps, 0);
      ++c[static_cast<std::size_t>(step)];
    }
  }
  budget.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return budget;
}

}  // namespace satstereo
