#include "satstereo/core/progress.h"

#include <gtest/gtest.h>

#include <vector>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

struct Recorder {
  std::vector<double> fractions;
  std::vector<std::string> messages;
  double cancel_above = 2.0;
};

int Record(double fraction, const char* message, void* user) {
  auto* r = static_cast<Recorder*>(user);
  r->fractions.push_back(fraction);
  r->messages.emplace_back(message);
  return fraction > r->cancel_above ? 0 : 1;
}

TEST(Progress, SubRangesNestIntoOneMonotonicFraction) {
  Recorder recorder;
  Progress root(&Record, &recorder);
  Progress second_half = root.Sub(0.5, 1.0);
  Progress inner = second_half.Sub(0.5, 1.0);  // [0.75, 1.0] of the root
  root.Report(0.25, "a");
  second_half.Report(0.0, "b");
  inner.Report(0.5, "c");
  inner.Report(2.0, "d");  // clamped
  ASSERT_EQ(recorder.fractions.size(), 4u);
  EXPECT_DOUBLE_EQ(recorder.fractions[0], 0.25);
  EXPECT_DOUBLE_EQ(recorder.fractions[1], 0.5);
  EXPECT_DOUBLE_EQ(recorder.fractions[2], 0.875);
  EXPECT_DOUBLE_EQ(recorder.fractions[3], 1.0);
  EXPECT_EQ(recorder.messages[2], "c");
}

TEST(Progress, ZeroFromTheCallbackCancels) {
  Recorder recorder;
  recorder.cancel_above = 0.5;
  Progress progress(&Record, &recorder);
  EXPECT_NO_THROW(progress.Report(0.4, "matching"));
  EXPECT_TRUE(test::ThrowsError([&] { progress.Report(0.6, "matching"); }, ErrorCategory::kCancelled, {"matching"}));
}

TEST(Progress, DoneIsReportedButCannotCancel) {
  Recorder recorder;
  recorder.cancel_above = 0.5;
  const Progress progress = Progress(&Record, &recorder).Sub(0.2, 0.8);
  EXPECT_NO_THROW(progress.Done("done"));  // the callback says 0: too late, not an error
  ASSERT_FALSE(recorder.fractions.empty());
  EXPECT_DOUBLE_EQ(recorder.fractions.back(), 0.8);  // the end of its sub-range
}

TEST(Progress, WithoutCallbackNothingHappens) {
  Progress progress;
  EXPECT_FALSE(progress.has_callback());
  EXPECT_NO_THROW(progress.Report(0.5, "x"));
}

}  // namespace
}  // namespace satstereo
