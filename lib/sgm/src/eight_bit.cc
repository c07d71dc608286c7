#include "eight_bit.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace satstereo::internal {

void ScaleTo8Bits(ImageView<const std::uint16_t> a, ImageView<const std::uint16_t> b, Image<std::uint8_t>* a8,
                  Image<std::uint8_t>* b8) {
  std::vector<std::int64_t> histogram(65536, 0);
  std::int64_t count = 0;
  for (auto view : {a, b}) {
    if (view.empty()) continue;
    for (int y = 0; y < view.height; ++y) {
      for (int x = 0; x < view.width; ++x) ++histogram[view(x, y)];
    }
    count += static_cast<std::int64_t>(view.width) * view.height;
  }
  int low = 0, high = 65535;
  for (std::int64_t seen = 0; low < 65535 && (seen += histogram[low]) < count / 200;) ++low;
  for (std::int64_t seen = 0; high > 0 && (seen += histogram[high]) < count / 200;) --high;
  const double scale = 255.0 / std::max(1, high - low);
  auto convert = [&](ImageView<const std::uint16_t> in, Image<std::uint8_t>* out) {
    if (out == nullptr || in.empty()) return;
    out->Reset(in.width, in.height);
    for (int y = 0; y < in.height; ++y) {
      for (int x = 0; x < in.width; ++x) {
        out->view()(x, y) = static_cast<std::uint8_t>(std::clamp(std::lround((in(x, y) - low) * scale), 0L, 255L));
      }
    }
  };
  convert(a, a8);
  convert(b, b8);
}

}  // namespace satstereo::internal
