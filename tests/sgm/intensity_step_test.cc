// The median horizontal step against cases with a known answer and against sorting every step.

#include "satstereo/sgm/intensity_step.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <vector>

namespace satstereo {
namespace {

TEST(MedianHorizontalStep, RampsAndEvenCounts) {
  // A ramp rising by 3 per column: every step is 3, whatever the rows do.
  Image<std::uint16_t> ramp(9, 5);
  for (int y = 0; y < ramp.height(); ++y)
    for (int x = 0; x < ramp.width(); ++x) ramp(x, y) = static_cast<std::uint16_t>(1000 - 7 * y + 3 * x);
  EXPECT_EQ(MedianHorizontalStep(ramp.view()), 3.0);

  // Rows 0 0 10: steps 0 and 10 in equal numbers, so the two middle ones average to 5.
  Image<std::uint16_t> even(3, 4);
  for (int y = 0; y < even.height(); ++y) {
    even(0, y) = 0;
    even(1, y) = 0;
    even(2, y) = 10;
  }
  EXPECT_EQ(MedianHorizontalStep(even.view()), 5.0);

  // Falling steps count by their size.
  Image<std::uint16_t> falling(4, 1);
  falling(0, 0) = 60000, falling(1, 0) = 59990, falling(2, 0) = 59980, falling(3, 0) = 59970;
  EXPECT_EQ(MedianHorizontalStep(falling.view()), 10.0);
}

TEST(MedianHorizontalStep, MaskedPixelsDoNotCount) {
  // Valid pixels rise by 4 per column; columns 3 - 7 hold no data, rise by 9 and sit far above.
  Image<std::uint16_t> image(11, 6);
  Image<std::uint8_t> valid(11, 6, 255);
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const bool masked = x >= 3 && x <= 7;
      image(x, y) = static_cast<std::uint16_t>(masked ? 5000 + 9 * x : 200 + 4 * x);
      valid(x, y) = masked ? 0 : 255;
    }
  }
  EXPECT_EQ(MedianHorizontalStep(image.view(), valid.view()), 4.0);
  // Unmasked, each row has steps 4 4 4 4 9 9 9 9 and two huge ones: the median is 9.
  EXPECT_EQ(MedianHorizontalStep(image.view()), 9.0);

  Image<std::uint8_t> none(11, 6, 0);
  EXPECT_EQ(MedianHorizontalStep(image.view(), none.view()), 0.0);
  Image<std::uint16_t> single(1, 7, 9);
  EXPECT_EQ(MedianHorizontalStep(single.view()), 0.0);
}

TEST(MedianHorizontalStep, EqualsTheMedianOfEverySortedStep) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> value(0, 2047), keep(0, 9);
  for (const auto& [w, h] : {std::pair{37, 23}, std::pair{64, 9}, std::pair{5, 101}}) {
    Image<std::uint16_t> image(w, h);
    Image<std::uint8_t> valid(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        image(x, y) = static_cast<std::uint16_t>(value(rng));
        valid(x, y) = keep(rng) == 0 ? 0 : 255;
      }
    std::vector<int> steps;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x + 1 < w; ++x)
        if (valid(x, y) && valid(x + 1, y)) steps.push_back(std::abs(image(x + 1, y) - image(x, y)));
    std::sort(steps.begin(), steps.end());
    const std::size_t n = steps.size();
    const double expected = (steps[(n - 1) / 2] + steps[n / 2]) / 2.0;
    EXPECT_EQ(MedianHorizontalStep(image.view(), valid.view()), expected) << w << " x " << h;
  }
}

}  // namespace
}  // namespace satstereo
