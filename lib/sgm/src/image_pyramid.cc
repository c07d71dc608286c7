#include "satstereo/sgm/image_pyramid.h"

#include <algorithm>

namespace satstereo {

namespace {

constexpr int kCoarsestDisparities = 32;
constexpr int kCoarsestSidePx = 48;
constexpr int kMaxLevels = 6;

// Each output pixel from the 2 x 2 block it covers (the last row and column repeated at odd sizes).
template <typename T, typename Combine>
Image<T> HalveBy(ImageView<const T> image, Combine combine) {
  const int w = (image.width + 1) / 2, h = (image.height + 1) / 2;
  Image<T> out(w, h);
  for (int y = 0; y < h; ++y) {
    const T* r0 = image.row(2 * y);
    const T* r1 = image.row(std::min(2 * y + 1, image.height - 1));
    T* o = out.view().row(y);
    for (int x = 0; x < w; ++x) {
      const int x0 = 2 * x, x1 = std::min(2 * x + 1, image.width - 1);
      o[x] = combine(r0[x0], r0[x1], r1[x0], r1[x1]);
    }
  }
  return out;
}

}  // namespace

Image<std::uint16_t> HalveImage(ImageView<const std::uint16_t> image) {
  return HalveBy(image, [](int a, int b, int c, int d) { return static_cast<std::uint16_t>((a + b + c + d + 2) / 4); });
}

Image<std::uint8_t> HalveMask(ImageView<const std::uint8_t> mask) {
  return HalveBy(mask, [](std::uint8_t a, std::uint8_t b, std::uint8_t c, std::uint8_t d) {
    return static_cast<std::uint8_t>(a != 0 && b != 0 && c != 0 && d != 0 ? 1 : 0);
  });
}

int AutomaticPyramidLevels(int width, int height, int disparities) {
  int levels = 0;
  int side = std::min(width, height);
  while (levels < kMaxLevels && (disparities + (1 << levels) - 1) >> levels > kCoarsestDisparities &&
         (side + 1) / 2 >= kCoarsestSidePx) {
    ++levels;
    side = (side + 1) / 2;
  }
  return levels;
}

}  // namespace satstereo
