// libFuzzer target: the pipeline configuration (`--config FILE`) read, checked, written back as
// config.effective.json and read again: a configuration the reader accepts must survive its own
// writer unchanged. Only satstereo::Error may leave the reader.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_json_input.h"
#include "satstereo/core/error.h"
#include "satstereo/pipeline/pipeline_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace satstereo;
  const std::optional<nlohmann::json> j = fuzz::ParseJson(data, size);
  if (!j) return 0;
  PipelineConfig c;
  try {
    c = PipelineConfigFromJson(*j, "fuzz input");
  } catch (const Error&) {
    return 0;
  }
  std::string why;
  if (!c.Check(&why)) return 0;
  const nlohmann::json written = PipelineConfigToJson(c);
  try {
    if (PipelineConfigToJson(PipelineConfigFromJson(written, "written")) != written) std::abort();
  } catch (const Error&) {
    std::abort();  // its own output refused
  }
  return 0;
}
