// libFuzzer target: a NITF (or any raster GDAL opens) as `satstereo dsm` reads a view: its size, the
// pixels' readability to the end, its acquisition date (NITF IDATIM, the TREs), USE00A sun angles and
// the RPC00B TRE, which is then validated. GDAL is not instrumented; satstereo's reading of what GDAL
// returns is. Only satstereo::Error may leave.

#include <cstddef>
#include <cstdint>

#include "fuzz_input_file.h"
#include "satstereo/core/error.h"
#include "satstereo/mvs/view_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace satstereo;
  static fuzz::InputFile file(".ntf");
  const std::string& path = file.Write(data, size);
  try {
    ReadViewInfo(ImageSpec{path, ""});
  } catch (const Error&) {
  }
  return 0;
}
