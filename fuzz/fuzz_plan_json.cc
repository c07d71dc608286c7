// libFuzzer target: plan.json, which `run`, `fuse` and `finish` read from a run folder that any
// engine's worker may have been handed. A plan the reader accepts must be accepted again once written.

#include <cstddef>
#include <cstdint>

#include "fuzz_json_input.h"
#include "satstereo/pipeline/plan_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace satstereo;
  return fuzz::ReadWriteReadBack(
      data, size, PlanFromJson, [](const RunPlan&) { return true; }, PlanToJson);
}
