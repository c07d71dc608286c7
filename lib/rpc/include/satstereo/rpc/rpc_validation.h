#pragma once

#include <string>
#include <vector>

#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

struct RpcIssue {
  enum class Severity { kWarning, kError };
  Severity severity = Severity::kError;
  std::string check;    // "scales", "coefficients", "denominator", "height_monotonic", "localization"
  std::string message;  // what is wrong, with the values
};

struct RpcValidationReport {
  std::vector<RpcIssue> issues;
  int localization_points = 0;  // pixels localized over the image and height range
  int localization_failures = 0;
  double max_round_trip_px = 0.0;    // worst |Project(Localize(p)) - p| over those pixels
  double min_abs_denominator = 0.0;  // smallest |den| seen inside the validity volume
  bool ok() const;                   // no error-severity issue
  std::string BriefReport() const;   // one line per issue, or "RPC OK ..."
};

// Checks an RPC over its validity volume (offset +- scale in every normalized axis, sampled on a
// grid): finite and positive scales, finite coefficients, denominators that do not vanish or change
// sign, an image displacement with height that keeps its direction (monotonic), and localization
// that converges with a round trip below 1e-6 px over the image. Reports every problem found
// rather than stopping at the first.
RpcValidationReport ValidateRpc(const RpcModel& rpc);

}  // namespace satstereo
