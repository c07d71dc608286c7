// libFuzzer target: the pipeline configuration (`--config FILE`) read, checked, written back as
// config.effective.json and read again: a configuration the reader accepts and Check() passes must
// survive its own writer unchanged. Only satstereo::Error may leave the reader.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_json_input.h"
#include "satstereo/pipeline/pipeline_config_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace satstereo;
  return fuzz::ReadWriteReadBack(
      data, size, PipelineConfigFromJson,
      [](const PipelineConfig& c) {
        std::string why;
        return c.Check(&why);
      },
      PipelineConfigToJson);
}
