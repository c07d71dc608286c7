// libFuzzer target: rectification.json (`satstereo rectify`'s output, read back by `match` and
// `triangulate`). A rectification the reader accepts must be accepted again once written.

#include <cstddef>
#include <cstdint>

#include "fuzz_json_input.h"
#include "satstereo/rectify/rectification_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace satstereo;
  return fuzz::ReadWriteReadBack(
      data, size, RectificationFromJson, [](const Rectification&) { return true; }, RectificationToJson);
}
