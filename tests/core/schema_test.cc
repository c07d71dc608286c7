// The field lists of option structs (core/schema.h): enum names both ways, the range checks Check()
// builds on, and the Markdown table the README's key tables come from.

#include "satstereo/core/schema.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace satstereo {

enum class Shape { kRound, kSquare };
template <>
struct EnumNames<Shape> {
  static constexpr EnumEntry<Shape> kValues[] = {{Shape::kRound, "round"}, {Shape::kSquare, "square"}};
};

namespace {

struct Inner {
  double weight = 0.5;
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"weight", "", 0, 1, "a share"}, o.weight);
  }
};

struct Outer {
  int count = 3;
  double length_m = 2.5;
  Shape shape = Shape::kSquare;
  bool on = true;
  std::vector<int> codes = {1, 2};
  std::optional<double> limit;
  Inner inner;
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"count", "items", 1, kUnbounded, "how many"}, o.count);
    visit(Field{"length_m", "m", kAboveZero, 10, "how long, a|b"}, o.length_m);
    visit(Field{"shape", "", 0, 0, "its shape"}, o.shape);
    visit(Field{"on", "", 0, 0, "whether"}, o.on);
    visit(Field{"codes", "", 0, 9, "digits"}, o.codes);
    visit(Field{"limit", "m", -5, 5, "optional bound"}, o.limit);
    visit(Field{"inner", "", 0, 0, "a section"}, o.inner);
  }
};

TEST(Schema, EnumNamesGoBothWaysAndRefuseOthers) {
  EXPECT_STREQ(EnumName(Shape::kRound), "round");
  Shape s = Shape::kRound;
  EXPECT_TRUE(EnumFromName("square", &s));
  EXPECT_EQ(s, Shape::kSquare);
  EXPECT_FALSE(EnumFromName("Square", &s));
  EXPECT_FALSE(EnumFromName("", &s));
  EXPECT_EQ(s, Shape::kSquare);
  EXPECT_EQ(EnumNameList<Shape>(), "round or square");
}

TEST(Schema, RangesNameTheKeyTheBoundAndTheValue) {
  Outer o;
  std::string why;
  EXPECT_TRUE(CheckFieldRanges(o, &why)) << why;
  o.count = 0;
  EXPECT_FALSE(CheckFieldRanges(o, &why, "top."));
  EXPECT_EQ(why, "top.count must be >= 1, got 0");
  o.count = 1;
  o.length_m = 0;
  EXPECT_FALSE(CheckFieldRanges(o, &why));
  EXPECT_EQ(why, "length_m must be in (0, 10], got 0");
  o.length_m = std::nan("");
  EXPECT_FALSE(CheckFieldRanges(o, &why));
  EXPECT_EQ(why, "length_m must be finite");
  o.length_m = 10;
  o.codes = {3, 10};
  EXPECT_FALSE(CheckFieldRanges(o, &why));
  EXPECT_EQ(why, "codes must be in [0, 9], got 10");
  o.codes = {};
  o.limit = -6;
  EXPECT_FALSE(CheckFieldRanges(o, &why));
  EXPECT_EQ(why, "limit must be in [-5, 5], got -6");
  o.limit.reset();
  // A section's fields are its own Check()'s.
  o.inner.weight = 7;
  EXPECT_TRUE(CheckFieldRanges(o, &why)) << why;
}

TEST(Schema, TheTableHoldsEveryFieldWithSectionsDotted) {
  EXPECT_EQ(FieldTable(Outer{}),
            "| key | default | unit | range | meaning |\n"
            "|---|---|---|---|---|\n"
            "| `count` | 3 | items | >= 1 | how many |\n"
            "| `length_m` | 2.5 | m | (0, 10] | how long, a\\|b |\n"
            "| `shape` | \"square\" |  | round or square | its shape |\n"
            "| `on` | true |  |  | whether |\n"
            "| `codes` | [1, 2] |  | [0, 9] | digits |\n"
            "| `limit` | null | m | [-5, 5] | optional bound |\n"
            "| `inner.weight` | 0.5 |  | [0, 1] | a share |\n");
}

}  // namespace
}  // namespace satstereo
