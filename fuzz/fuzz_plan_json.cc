// libFuzzer target: plan.json, which `run`, `fuse` and `finish` read from a run folder that any
// engine's worker may have been handed. A plan the reader accepts must be accepted again once written.

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_json_input.h"
#include "satstereo/core/error.h"
#include "satstereo/pipeline/plan.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace satstereo;
  const std::optional<nlohmann::json> j = fuzz::ParseJson(data, size);
  if (!j) return 0;
  RunPlan plan;
  try {
    plan = PlanFromJson(*j, "fuzz input");
  } catch (const Error&) {
    return 0;
  }
  try {
    const nlohmann::json written = PlanToJson(plan);
    if (PlanToJson(PlanFromJson(written, "written")) != written) std::abort();
  } catch (const Error&) {
    std::abort();  // its own output refused
  }
  return 0;
}
