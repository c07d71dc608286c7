// A program built against the installed satstereo package, as a user's project would be: through
// CMake's find_package(SatStereo) or through pkg-config. It uses the core, the version, and the WLS
// filter, which links OpenCV's ximgproc.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "satstereo/core/error.h"
#include "satstereo/core/image.h"
#include "satstereo/core/version.h"
#include "satstereo/sgm/wls_filter.h"

int main() {
  using namespace satstereo;
  Image<float> image(33, 5, 1.5f);
  float sum = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) sum += image(x, y);
  if (sum != 33 * 5 * 1.5f) return 1;
  if (std::strcmp(LibraryVersion(), SATSTEREO_VERSION_STRING) != 0) return 2;

  // A constant disparity of 3 with one hole: the filter keeps it at 3 and fills the hole.
  Image<std::uint16_t> left(40, 30, 100);
  DisparityMaps maps;
  maps.left.Reset(40, 30);
  maps.right.Reset(40, 30);
  maps.confidence.Reset(40, 30);
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 40; ++x) {
      maps.left(x, y) = 3.0f;
      maps.right(x, y) = 3.0f;
      maps.confidence(x, y) = 1.0f;
    }
  }
  maps.left(20, 15) = std::nanf("");
  maps.confidence(20, 15) = 0.0f;
  WlsOptions wls;
  wls.fill = true;
  ApplyWls(left.view(), 0, 7, wls, &maps);
  if (!(std::abs(maps.left(20, 15) - 3.0f) < 0.01f)) return 3;

  std::printf("consumer ok: %dx%d image, I/O exit code %d, satstereo %s, WLS filled\n", image.width(), image.height(),
              ExitCodeFor(ErrorCategory::kIo), LibraryVersion());
  return 0;
}
