// Option structs as JSON (io/options_json.h): every field written, read back to itself; absent keys
// keep what the struct holds; unknown keys, wrong types, names and numbers that do not fit are
// refused with the source and the dotted key.

#include "satstereo/io/options_json.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace satstereo {

enum class Colour { kRed, kGreen };
template <>
struct EnumNames<Colour> {
  static constexpr EnumEntry<Colour> kValues[] = {{Colour::kRed, "red"}, {Colour::kGreen, "green"}};
};

namespace {

struct Part {
  int size = 4;
  std::vector<std::uint8_t> labels = {6};
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"size", "", 0, 9, ""}, o.size);
    visit(Field{"labels", "", 0, 255, ""}, o.labels);
  }
};

struct Whole {
  Colour colour = Colour::kGreen;
  double gain = 1.5;
  std::optional<std::array<double, 2>> range;
  std::vector<std::string> names;
  Part part;
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"colour", "", 0, 0, ""}, o.colour);
    visit(Field{"gain", "", 0, 9, ""}, o.gain);
    visit(Field{"range", "", 0, 9, ""}, o.range);
    visit(Field{"names", "", 0, 0, ""}, o.names);
    visit(Field{"part", "", 0, 0, ""}, o.part);
  }
};

std::string Refusal(const char* text) {
  Whole w;
  try {
    ReadOptionsJson(nlohmann::json::parse(text), &w, "", "w.json");
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kInvalidInput);
    return e.what();
  }
  return "accepted";
}

TEST(OptionsJson, EveryFieldIsWrittenAndReadsBackToItself) {
  Whole w;
  w.colour = Colour::kRed;
  w.range = std::array<double, 2>{1, 2};
  w.names = {"a", "b"};
  w.part.labels = {2, 255};
  const nlohmann::json j = OptionsToJson(w);
  EXPECT_EQ(j, nlohmann::json::parse(R"({"colour": "red", "gain": 1.5, "range": [1.0, 2.0], "names": ["a", "b"],
                                         "part": {"size": 4, "labels": [2, 255]}})"));
  Whole back;
  ReadOptionsJson(j, &back, "", "j");
  EXPECT_EQ(OptionsToJson(back), j);
  EXPECT_EQ(OptionsToJson(Whole{})["range"], nullptr);
}

TEST(OptionsJson, AbsentKeysKeepWhatTheStructHolds) {
  Whole w;
  w.part.size = 7;
  w.colour = Colour::kRed;
  ReadOptionsJson(nlohmann::json::parse(R"({"part": {"labels": []}, "range": null})"), &w, "", "w.json");
  EXPECT_EQ(w.part.size, 7);
  EXPECT_TRUE(w.part.labels.empty());
  EXPECT_EQ(w.colour, Colour::kRed);
  EXPECT_FALSE(w.range);
}

TEST(OptionsJson, RefusalsNameTheSourceAndTheDottedKey) {
  EXPECT_EQ(Refusal(R"({"part": {"sise": 3}})"),
            "w.json: unknown key \"part.sise\" (README: the table of configuration keys)");
  EXPECT_EQ(Refusal(R"({"colour": "blue"})"), "w.json: colour must be red or green, got \"blue\"");
  EXPECT_EQ(Refusal(R"({"colour": 1})"), "w.json: colour must be red or green, got 1");
  EXPECT_EQ(Refusal(R"({"part": {"size": 2.5}})"), "w.json: part.size must be a whole number, got 2.5");
  EXPECT_EQ(Refusal(R"({"part": {"size": 4294967297}})"),
            "w.json: part.size must be a whole number in [-2147483648, 2147483647], got 4294967297");
  EXPECT_EQ(Refusal(R"({"part": {"labels": [2, 256]}})"), "w.json: part.labels holds 256, not a label code (0 - 255)");
  EXPECT_EQ(Refusal(R"({"part": {"labels": [-1]}})"), "w.json: part.labels holds -1, not a label code (0 - 255)");
  EXPECT_EQ(Refusal(R"({"part": 3})"), "w.json: part must be an object");
  EXPECT_EQ(Refusal(R"({"range": [1]})"), "w.json: range must be a list of 2, got [1]");
  EXPECT_EQ(Refusal(R"({"gain": true})"), "w.json: gain must be a finite number, got true");
  EXPECT_EQ(Refusal(R"([1])"), "w.json: the configuration must be a JSON object");
}

// A report's record: maps by number written with their keys as text; WhenSet() keys left out while
// unset or empty, written once measured; NaN as null.
struct Scores {
  double mean = 0;
  std::map<double, double> by_threshold;
  std::map<std::uint8_t, double> by_class;
  std::optional<Part> extra;
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"mean", "", 0, 0, ""}, o.mean);
    visit(Field{"by_threshold", "", 0, 0, ""}, o.by_threshold);
    visit(WhenSet(Field{"by_class", "", 0, 0, ""}), o.by_class);
    visit(WhenSet(Field{"extra", "", 0, 0, ""}), o.extra);
  }
};

TEST(OptionsJson, ARecordsNumberKeysAreTextAndItsWhenSetKeysAppearOnceMeasured) {
  Scores s;
  s.mean = std::numeric_limits<double>::quiet_NaN();
  s.by_threshold = {{0.5, 0.25}, {3, 0.125}};
  EXPECT_EQ(RecordToJson(s), nlohmann::json::parse(R"({"mean": null, "by_threshold": {"0.5": 0.25, "3": 0.125}})"));
  s.by_class = {{6, 0.75}, {17, 0.5}};
  s.extra = Part{};
  EXPECT_EQ(RecordToJson(s), nlohmann::json::parse(R"({"mean": null, "by_threshold": {"0.5": 0.25, "3": 0.125},
                                                      "by_class": {"6": 0.75, "17": 0.5},
                                                      "extra": {"size": 4, "labels": [6]}})"));
}

}  // namespace
}  // namespace satstereo
