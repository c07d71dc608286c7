#pragma once

// What `satstereo eval ... --report DIR` writes, so that a person can look rather than read:
// metrics.json, metrics.csv (the same, one "key,value" row per number), error.tif (the |error| map
// as a Float32 COG, NaN where not scored, georeferenced like the ground truth), error_rgb.tif (the
// same colour-mapped, an RGB COG), error.png (the same
// colour-mapped from 0 to a scale, black where not scored, with a colour bar and its end values) and,
// with labels, confusion.png (ground-truth classes in rows, predicted in columns plus "other",
// rows normalized: white 0, dark blue 1, the codes on the margins).

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/eval/dsm_metrics.h"
#include "satstereo/eval/loss_budget.h"
#include "satstereo/eval/stereo_metrics.h"

namespace satstereo {

// The metrics' JSON is their records' (RecordToJson: StereoMetrics, DsmMetrics). The loss budget's:
// {"cells", "steps": {name: cells}, "per_class": {code: {"cells", "steps"}}, "metrics", "jobs", ...},
// its steps by name (a count per LossStep) and its cells that some pair got right beside them.
// NaN as null.
nlohmann::json LossBudgetToJson(const LossBudget& b);

struct ReportMaps {
  ImageView<const float> abs_error;
  double scale = 5;         // the colour map's top
  std::string unit = "px";  // "px" or "m"
  bool georeferenced = false;
  std::array<double, 6> geotransform{0, 1, 0, 0, 0, 1};
  std::string crs;
  std::vector<std::uint8_t> classes;                 // with a confusion matrix
  std::vector<std::vector<std::int64_t>> confusion;  // empty: no confusion.png
};

// Writes the report into dir (created if missing); every file appears only complete. Error(kIo)
// names the file that could not be written.
void WriteEvaluationReport(const std::string& dir, const nlohmann::json& metrics, const ReportMaps& maps);

// Flattens a JSON object to "key,value" CSV rows (nested keys joined with '.', arrays indexed).
std::string MetricsCsv(const nlohmann::json& metrics);

}  // namespace satstereo
