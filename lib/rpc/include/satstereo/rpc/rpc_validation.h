#pragma once

#include <string>
#include <vector>

#include "satstereo/core/schema.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

struct RpcIssue {
  enum class Severity { kWarning, kError };
  Severity severity = Severity::kError;
  std::string check;    // "scales", "coefficients", "denominator", "height_monotonic", "localization"
  std::string message;  // what is wrong, with the values

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"severity", "", 0, 0, "error or warning"}, o.severity);
    visit(Field{"check", "", 0, 0, "scales, coefficients, denominator, height_monotonic or localization"}, o.check);
    visit(Field{"message", "", 0, 0, "what is wrong, with the values"}, o.message);
  }
};
template <>
struct EnumNames<RpcIssue::Severity> {
  static constexpr EnumEntry<RpcIssue::Severity> kValues[] = {{RpcIssue::Severity::kWarning, "warning"},
                                                              {RpcIssue::Severity::kError, "error"}};
};

struct RpcValidationReport {
  std::vector<RpcIssue> issues;
  int localization_points = 0;  // pixels localized over the image and height range
  int localization_failures = 0;
  double max_round_trip_px = 0.0;    // worst |Project(Localize(p)) - p| over those pixels
  double min_abs_denominator = 0.0;  // smallest |den| seen inside the validity volume
  bool ok() const;                   // no error-severity issue
  std::string BriefReport() const;   // one line per issue, or "RPC OK ..."

  // The record; its readers add ok().
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"issues", "", 0, 0, "every problem found"}, o.issues);
    visit(Field{"localization_points", "", 0, 0, "pixels localized over the image and height range"},
          o.localization_points);
    visit(Field{"localization_failures", "", 0, 0, "of those, the ones that did not converge"},
          o.localization_failures);
    visit(Field{"max_round_trip_px", "px", 0, 0, "worst |Project(Localize(p)) - p|"}, o.max_round_trip_px);
    visit(Field{"min_abs_denominator", "", 0, 0, "smallest |den| inside the validity volume"}, o.min_abs_denominator);
  }
};

// Checks an RPC over its validity volume (offset +- scale in every normalized axis, sampled on a
// grid): finite and positive scales, finite coefficients, denominators that do not vanish or change
// sign, an image displacement with height that keeps its direction (monotonic), and localization
// that converges with a round trip below 1e-6 px over the image. Reports every problem found
// rather than stopping at the first.
RpcValidationReport ValidateRpc(const RpcModel& rpc);

}  // namespace satstereo
