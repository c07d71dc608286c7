#pragma once

// A run's loss budget on a synthetic scene: for every ground-truth cell the DSM misses or gets wrong
// by the threshold or more, the step that lost it, per class. It reads the run's diagnostics
// (PipelineConfig::diagnostics: each job's fate.tif, disparity.tif and rectification.json) and the
// scene's oracle (satstereo synth: the truth and each view's visibility map), and follows each truth
// cell through each pair that sees it: projected into the pair's rectified crops with the RPCs at its
// true height, the left pixel's fate says what the matcher and the job did with it, and its disparity
// against the true one whether the match was right.

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "satstereo/eval/dsm_metrics.h"

namespace satstereo {

// The steps a cell can be lost at, in the order a cell is charged to the first that applies: a cell
// that one pair matched right and fusion lost is fusion's, not the other pairs' matchers'.
enum class LossStep : std::uint8_t {
  kMeasured = 0,          // within the threshold: not lost
  kNoPairSaw,             // no pair has both views seeing it (the visibility bound)
  kNoJob,                 // seen, but no job's diagnostics cover it (a tile outside the AOI, a failed job)
  kFusionFilled,          // a pair's point was right; the cell had no point and hole filling set it
  kFusionLevelled,        // a pair's point was right; the cell has a label the run levels (flat_regions)
  kFusionOutvoted,        // a pair's point was right; the fused height is not (the median, its label rules)
  kDroppedTriangulation,  // matched right, dropped by triangulation (residual, angle)
  kDroppedLabelCheck,     // matched right, dropped by the label consistency check
  kMatchedTooLow,         // pairs matched it, wrongly (|disparity error| above the threshold's), most too low
  kMatchedTooHigh,        // ... most too high
  kRejectedLeftRight,     // every pair that saw it rejected it; most by the left-right check
  kRejectedUnique,        // ... by the uniqueness test
  kRejectedRangeEnd,      // ... at the range's ends
  kRejectedNoRange,       // ... coarse to fine left it nothing to search
  kRejectedSpeckle,       // ... as a speckle
  kRejectedMedian,        // ... by the median filter
  kNotMatched,            // ... masked, outside the crops
};
inline constexpr int kLossSteps = 17;
const char* LossStepName(LossStep step);

// Of a budget's cells per step (LossBudget::steps, or one class's), those the DSM has right or that
// some pair matched right (measured, lost by fusion or dropped after the match): the most that any
// fusion of the run's matches could reach.
std::int64_t CellsSomePairGotRight(const std::vector<std::int64_t>& steps);

struct LossBudgetOptions {
  DsmEvalOptions eval;  // crop_to_dsm and the threshold as `satstereo eval dsm` takes them
};

// What one pair did with the truth cells both its views see (all cells, not only the lost ones).
struct PairTally {
  std::int64_t seen = 0, right = 0, wrong = 0,
               rejected = 0;  // right / wrong: a disparity within / past the threshold's

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"seen", "", 0, 0, "truth cells both views of the pair see"}, o.seen);
    visit(Field{"right", "", 0, 0, "of those, matched within the threshold's disparity"}, o.right);
    visit(Field{"wrong", "", 0, 0, "matched past it"}, o.wrong);
    visit(Field{"rejected", "", 0, 0, "matched, then rejected by a filter"}, o.rejected);
  }
};

struct PairLosses {
  std::array<int, 2> images{};  // the run's image indices
  PairTally all;
  std::map<std::uint8_t, PairTally> per_class;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"images", "", 0, 0, "the run's image indices"}, o.images);
    visit(Field{"all", "", 0, 0, "every class"}, o.all);
    visit(Field{"per_class", "", 0, 0, "by the truth's label code"}, o.per_class);
  }
};

struct LossBudget {
  DsmMetrics metrics;               // the DSM against the truth, with the visibility bound
  std::int64_t cells = 0;           // truth cells scored
  std::vector<std::int64_t> steps;  // cells per LossStep, all classes
  std::map<std::uint8_t, std::int64_t> class_cells;
  std::map<std::uint8_t, std::vector<std::int64_t>> class_steps;  // by the truth's label
  std::vector<PairLosses> pairs;                                  // by the plan's pair index
  int jobs = 0, jobs_without_diagnostics = 0;
  double seconds = 0;
};

// `run`: a run folder (satstereo dsm --diagnostics, or a config with diagnostics); `manifest`: the
// synth manifest of its scene. Throws Error(kInvalidInput) when the run has no diagnostics at all or
// its images are not the scene's views, Error(kIo) for unreadable files.
LossBudget ComputeLossBudget(const std::string& run, const std::string& manifest, const LossBudgetOptions& options);

}  // namespace satstereo
