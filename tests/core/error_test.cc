#include "satstereo/core/error.h"

#include <gtest/gtest.h>

#include <set>

namespace satstereo {
namespace {

const ErrorCategory kAll[] = {ErrorCategory::kInvalidInput,       ErrorCategory::kMissingRpc,
                              ErrorCategory::kDegenerateGeometry, ErrorCategory::kNoOverlap,
                              ErrorCategory::kNumericalFailure,   ErrorCategory::kIo,
                              ErrorCategory::kOutOfMemoryBudget,  ErrorCategory::kCancelled};

TEST(Error, EveryCategoryHasItsOwnExitCodeAboveTheUsageCodes) {
  std::set<int> codes;
  for (ErrorCategory c : kAll) {
    const int code = ExitCodeFor(c);
    EXPECT_GE(code, 3) << EnumName(c);    // 0 success, 1 internal, 2 usage
    EXPECT_LE(code, 125) << EnumName(c);  // shells reserve 126+
    codes.insert(code);
  }
  EXPECT_EQ(codes.size(), std::size(kAll));
}

TEST(Error, DocumentedCodesAreStable) {
  // README.md documents these numbers; scripts depend on them.
  EXPECT_EQ(ExitCodeFor(ErrorCategory::kInvalidInput), 3);
  EXPECT_EQ(ExitCodeFor(ErrorCategory::kMissingRpc), 4);
  EXPECT_EQ(ExitCodeFor(ErrorCategory::kIo), 8);
  EXPECT_EQ(ExitCodeFor(ErrorCategory::kCancelled), 10);
}

TEST(Error, CarriesCategoryAndMessage) {
  try {
    throw Error(ErrorCategory::kMissingRpc, "img_03.ntf: no RPC00B");
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "img_03.ntf: no RPC00B");
    const auto* error = dynamic_cast<const Error*>(&e);
    ASSERT_NE(error, nullptr);
    EXPECT_EQ(error->category(), ErrorCategory::kMissingRpc);
    EXPECT_STREQ(EnumName(error->category()), "missing RPC");
  }
}

}  // namespace
}  // namespace satstereo
