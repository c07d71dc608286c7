// libFuzzer target: rectification.json (`satstereo rectify`'s output, read back by `match` and
// `triangulate`). A rectification the reader accepts must be accepted again once written.

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_json_input.h"
#include "satstereo/core/error.h"
#include "satstereo/rectify/rectification_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace satstereo;
  const std::optional<nlohmann::json> j = fuzz::ParseJson(data, size);
  if (!j) return 0;
  Rectification r;
  try {
    r = RectificationFromJson(*j, "fuzz input");
  } catch (const Error&) {
    return 0;
  }
  try {
    const nlohmann::json written = RectificationToJson(r);
    if (RectificationToJson(RectificationFromJson(written, "written")) != written) std::abort();
  } catch (const Error&) {
    std::abort();  // its own output refused
  }
  return 0;
}
