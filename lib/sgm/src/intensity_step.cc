#include "satstereo/sgm/intensity_step.h"

#include <cstdlib>
#include <vector>

namespace satstereo {

double MedianHorizontalStep(ImageView<const std::uint16_t> image, ImageView<const std::uint8_t> valid) {
  // A histogram of the steps: exact, one pass, and the same for any thread count.
  std::vector<std::int64_t> histogram(65536, 0);
  std::int64_t total = 0;
  for (int y = 0; y < image.height; ++y) {
    const std::uint16_t* row = image.row(y);
    const std::uint8_t* mask = valid.empty() ? nullptr : valid.row(y);
    for (int x = 0; x + 1 < image.width; ++x) {
      if (mask != nullptr && (mask[x] == 0 || mask[x + 1] == 0)) continue;
      ++histogram[static_cast<std::size_t>(std::abs(int{row[x + 1]} - int{row[x]}))];
      ++total;
    }
  }
  if (total == 0) return 0.0;
  // The lower and upper middle steps, averaged for an even count.
  const std::int64_t lower = (total - 1) / 2, upper = total / 2;
  std::int64_t seen = 0;
  double sum = 0.0;
  bool have_lower = false;
  for (std::size_t step = 0; step < histogram.size(); ++step) {
    seen += histogram[step];
    if (!have_lower && seen > lower) {
      sum += static_cast<double>(step);
      have_lower = true;
    }
    if (seen > upper) return (sum + static_cast<double>(step)) / 2.0;
  }
  return sum;
}

}  // namespace satstereo
