// What messages quote: sizes (byte_count.h) and text from users' files (abbreviated.h).

#include <gtest/gtest.h>

#include <string>

#include "satstereo/core/abbreviated.h"
#include "satstereo/core/byte_count.h"

namespace satstereo {
namespace {

TEST(ByteCount, SaysTheSizeInTheUnitThatShowsIt) {
  // A 10 KB allocation was "0 MiB".
  EXPECT_EQ(ByteCount(0), "0 bytes");
  EXPECT_EQ(ByteCount(1023), "1023 bytes");
  EXPECT_EQ(ByteCount(10240), "10 KiB");
  EXPECT_EQ(ByteCount(1536), "1.5 KiB");
  EXPECT_EQ(ByteCount(std::uint64_t{300} << 20), "300 MiB");
  EXPECT_EQ(ByteCount(std::uint64_t{5} << 30), "5.0 GiB");
  EXPECT_EQ(ByteCount(~std::uint64_t{0}), "16 EiB");
}

TEST(Abbreviated, KeepsShortTextAndCutsLongTextOnACharacterBoundary) {
  EXPECT_EQ(Abbreviated("tile_size_px"), "tile_size_px");
  EXPECT_EQ(Abbreviated(std::string(100, 'k'), 10), "kkkkkkkkkk... (100 bytes)");
  // "é" is two bytes: a cut inside it moves before it.
  const std::string accents = "aaaaaaaaa\xC3\xA9zzzz";
  EXPECT_EQ(Abbreviated(accents, 10), "aaaaaaaaa... (15 bytes)");
  EXPECT_EQ(Abbreviated(accents, 11), "aaaaaaaaa\xC3\xA9... (15 bytes)");
}

}  // namespace
}  // namespace satstereo
