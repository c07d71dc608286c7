#pragma once

// The call between ApplyWls (wls_filter.cc) and its OpenCV ximgproc plug-in (wls_plugin.cc, built as
// libsatstereo_wls.so). ximgproc brings Debian's GUI and video stacks, 19 libraries whose loading
// cost every satstereo process 44 ms at start-up; the plug-in is loaded when WLS is first asked for.

#include <cstddef>
#include <cstdint>

namespace satstereo::internal {

// Both disparity maps in OpenCV's 1/16 px (row-major, `width` floats a row) and the 8-bit guide.
struct WlsPluginCall {
  int width = 0, height = 0;
  const float* left16 = nullptr;
  const float* right16 = nullptr;
  const std::uint8_t* guide = nullptr;
  std::ptrdiff_t guide_stride = 0;
  double lambda = 0, sigma_color = 0;
  int lr_threshold16 = 0, discontinuity_radius = 0;
  float* filtered = nullptr;  // out: width * height
};

// Returns 0, or else writes OpenCV's reason into error (terminated, at most error_size bytes).
using WlsPluginFunction = int (*)(const WlsPluginCall* call, char* error, std::size_t error_size);
inline constexpr char kWlsPluginSymbol[] = "satstereo_wls_filter_v1";

}  // namespace satstereo::internal
