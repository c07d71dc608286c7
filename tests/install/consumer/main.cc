// A program built against the installed satstereo package, as a user's project would be.
#include <cstdio>

#include "satstereo/core/error.h"
#include "satstereo/core/image.h"

int main() {
  satstereo::Image<float> image(33, 5, 1.5f);
  float sum = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) sum += image(x, y);
  if (sum != 33 * 5 * 1.5f) return 1;
  std::printf("consumer ok: %dx%d image, I/O exit code %d\n", image.width(), image.height(),
              satstereo::ExitCodeFor(satstereo::ErrorCategory::kIo));
  return 0;
}
