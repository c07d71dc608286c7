#include "satstereo/core/image.h"

#include <gtest/gtest.h>

#include <cstdint>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

template <typename T>
class ImageTypedTest : public ::testing::Test {};
using PixelTypes = ::testing::Types<std::uint8_t, std::uint16_t, std::int16_t, float, double, std::uint64_t>;
TYPED_TEST_SUITE(ImageTypedTest, PixelTypes);

TYPED_TEST(ImageTypedTest, RowsAre64ByteAlignedAtOddSizes) {
  for (int width : {1, 7, 63, 65, 1031}) {
    Image<TypeParam> image(width, 5);
    EXPECT_GE(image.stride(), width);
    for (int y = 0; y < image.height(); ++y) {
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(image.row(y)) % 64, 0u) << "width " << width << " row " << y;
    }
  }
}

TYPED_TEST(ImageTypedTest, PixelAccessMatchesStrideLayout) {
  Image<TypeParam> image(13, 7);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 13; ++x) image(x, y) = static_cast<TypeParam>(x + 100 * y);
  const TypeParam* base = image.data();
  EXPECT_EQ(base[3 * image.stride() + 5], static_cast<TypeParam>(305));
  ImageView<const TypeParam> view = image.view();
  EXPECT_EQ(view(12, 6), static_cast<TypeParam>(612));
  const auto crop = view.Crop(2, 3, 4, 2);
  EXPECT_EQ(crop.width, 4);
  EXPECT_EQ(crop.height, 2);
  EXPECT_EQ(crop(0, 0), static_cast<TypeParam>(302));
  EXPECT_EQ(crop(3, 1), static_cast<TypeParam>(405));
}

TEST(Image, FillCloneAndMove) {
  Image<float> a(9, 4, 2.5f);
  Image<float> b = a.Clone();
  b(8, 3) = -1.0f;
  EXPECT_EQ(a(8, 3), 2.5f);
  EXPECT_EQ(b(0, 0), 2.5f);
  Image<float> c = std::move(b);
  EXPECT_EQ(c(8, 3), -1.0f);
  EXPECT_EQ(b.width(), 0);  // NOLINT(bugprone-use-after-move): a moved-from image is empty
  EXPECT_TRUE(b.empty());
}

TEST(Image, NegativeSizeIsInvalidInput) {
  EXPECT_TRUE(test::ThrowsError([&] { Image<std::uint8_t> image(-3, 4); }, ErrorCategory::kInvalidInput, {"-3"}));
}

TEST(Image, AbsurdSizeIsRefusedBeforeAllocating) {
  EXPECT_TRUE(test::ThrowsError([&] { Image<double> image(2000000000, 2000000000); }, ErrorCategory::kInvalidInput,
                                {"absurd"}));
}

TEST(Image, EmptyImageIsValid) {
  Image<std::uint16_t> image(0, 0);
  EXPECT_TRUE(image.empty());
  EXPECT_TRUE(image.view().empty());
}

}  // namespace
}  // namespace satstereo
