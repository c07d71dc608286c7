#include "satstereo/core/invocation.h"

#include <gtest/gtest.h>

#include <regex>

#include "satstereo/core/calendar.h"
#include "satstereo/core/version.h"

namespace satstereo {
namespace {

TEST(Invocation, QuotesOnlyWhatAShellWouldSplitOrExpand) {
  EXPECT_EQ(ShellQuoted("--out"), "--out");
  EXPECT_EQ(ShellQuoted("/data/img_01.ntf:/data/img_01.RPB"), "/data/img_01.ntf:/data/img_01.RPB");
  EXPECT_EQ(ShellQuoted("two words"), "'two words'");
  EXPECT_EQ(ShellQuoted("$HOME"), "'$HOME'");
  EXPECT_EQ(ShellQuoted("it's"), "'it'\\''s'");
  EXPECT_EQ(ShellQuoted(""), "''");
}

TEST(Invocation, HoldsTheCommandLineOnceSet) {
  const char* argv[] = {"satstereo", "dsm", "a b.ntf", "--out", "run"};
  SetInvocation(5, argv);
  EXPECT_EQ(Invocation(), "satstereo dsm 'a b.ntf' --out run");
}

TEST(Invocation, GivesTheTimeAsIso8601Utc) {
  EXPECT_TRUE(std::regex_match(UtcTimeNow(),
                               std::regex(R"(20[0-9]{2}-[01][0-9]-[0-3][0-9]T[0-2][0-9]:[0-5][0-9]:[0-5][0-9]Z)")))
      << UtcTimeNow();
}

TEST(Calendar, RoundsToTheSecondBeforeSplittingTheDay) {
  // Half a second before midnight is the next day's 00:00:00, not 23:00:00 of the same day.
  EXPECT_EQ(IsoDateTimeOfDays(DaysSinceEpoch(2020, 2, 28, 23, 59, 59.7)), "2020-02-29T00:00:00Z");
  EXPECT_EQ(IsoDateTimeOfDays(DaysSinceEpoch(2020, 2, 28, 23, 59, 59.2)), "2020-02-28T23:59:59Z");
  EXPECT_EQ(IsoDateTimeOfDays(DaysSinceEpoch(1969, 12, 31, 12, 0, 0)), "1969-12-31T12:00:00Z");
}

TEST(Version, TheLibraryIsTheVersionOfItsHeader) {
  EXPECT_STREQ(LibraryVersion(), SATSTEREO_VERSION_STRING);
  EXPECT_EQ(SATSTEREO_VERSION_NUMBER,
            10000 * SATSTEREO_VERSION_MAJOR + 100 * SATSTEREO_VERSION_MINOR + SATSTEREO_VERSION_PATCH);
}

}  // namespace
}  // namespace satstereo
