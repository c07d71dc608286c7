// libFuzzer target: the date-time forms of image metadata (NITF CCYYMMDDhhmmss, TIFF, ISO 8601). A
// date it accepts must print back as ISO 8601 and parse again to the same date.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "satstereo/io/image_metadata.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace satstereo;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::optional<AcquisitionTime> t = ParseAcquisitionTime(text);
  if (!t) return 0;
  const std::optional<AcquisitionTime> again = ParseAcquisitionTime(t->ToIso8601());
  if (!again || again->ToIso8601() != t->ToIso8601()) std::abort();
  return 0;
}
