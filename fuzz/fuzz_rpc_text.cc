// libFuzzer target: the stand-alone RPC formats (key: value text, DigitalGlobe .RPB, OSSIM keyword
// lists, Airbus DIMAP and DigitalGlobe XML, rpcm JSON), then what a command does with the model it
// gets: the validation of `rpc check`, a localization and a projection. Only satstereo::Error may
// leave (an invalid input is a clear error); anything else is a finding.

#include <cstddef>
#include <cstdint>
#include <string>

#include "satstereo/core/error.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rpc/rpc_validation.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace satstereo;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const RpcModel rpc = ParseRpcText(text, "fuzz input");
    if (!ValidateRpc(rpc).ok()) return 0;
    double lon = 0, lat = 0;
    rpc.Localize(rpc.samp_off, rpc.line_off, rpc.height_off, &lon, &lat);
    rpc.Project(lon, lat, rpc.height_off);
  } catch (const Error&) {
  }
  return 0;
}
