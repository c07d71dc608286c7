#pragma once

// One description per struct that crosses the process's boundary: options, and the records a run
// writes and reads back (plans, statuses, summaries). Each struct lists its fields once, in a static
//   template <typename Self, typename Visitor> static void Fields(Self& o, Visitor&& visit)
// that calls visit(Field{key, unit, min, max, help}, o.member) for every member, in order. That one
// list drives the JSON reader and writer (io/options_json.h), the range checks of Check()
// (CheckFieldRanges below), the command-line flags of the commands that expose a struct, Python's
// option classes and the README's tables of keys (FieldTable below), so a field cannot be known to
// one and missing from another. A member that is itself such a struct is a section: its fields are
// visited under its key.
//
// Enums name their values once, in a specialization of EnumNames next to the enum; EnumName and
// EnumFromName are the one pair of conversions for every enum.

#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "satstereo/core/check.h"

namespace satstereo {

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();
// As a minimum: any number above 0 (the smallest positive double, so ">= kAboveZero" is "> 0").
inline constexpr double kAboveZero = std::numeric_limits<double>::denorm_min();

struct Field {
  const char* key;
  const char* unit;  // "px", "m", "deg", "%", "MiB", "cost", ... ; "" for none
  // Inclusive bounds of a number, or of each number of a list: -kUnbounded / kUnbounded for none,
  // kAboveZero for "> 0". Ignored for booleans, names and strings (write 0, 0).
  double min;
  double max;
  const char* help;  // what the field does
  // A second name on the command line of a command that exposes the field, besides the key with dashes
  // (both after "--" and the command's prefix): a shorter one, or for a boolean "!name", a flag that
  // sets it false. One that starts with "--" is the flag as written, without the prefix (a short
  // name for a field of a section: "--max-pairs" for selection.max_pairs).
  const char* flag = nullptr;
  // A record's key written only when it was measured: left out when its optional is unset or its map
  // or list is empty (eval's keys that need labels or visibility maps). See WhenSet().
  bool omit_unset = false;
};

// `f`, left out of a record's JSON when unset or empty.
constexpr Field WhenSet(Field f) {
  f.omit_unset = true;
  return f;
}

template <typename E>
struct EnumEntry {
  E value;
  const char* name;
};

// Specialized next to each enum: static constexpr EnumEntry<E> kValues[] = {{E::kA, "a"}, ...};
template <typename E>
struct EnumNames;

template <typename E>
concept NamedEnum = std::is_enum_v<E> && requires {
  EnumNames<E>::kValues;
};

template <NamedEnum E>
const char* EnumName(E value) {
  for (const auto& entry : EnumNames<E>::kValues) {
    if (entry.value == value) return entry.name;
  }
  return "?";
}

// False (and *value untouched) for a name outside the table.
template <NamedEnum E>
bool EnumFromName(std::string_view name, E* value) {
  for (const auto& entry : EnumNames<E>::kValues) {
    if (name == entry.name) {
      *value = entry.value;
      return true;
    }
  }
  return false;
}

// "a, b or c": for messages and help.
template <NamedEnum E>
std::string EnumNameList() {
  std::string out;
  const std::size_t n = std::size(EnumNames<E>::kValues);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) out += i + 1 == n ? " or " : ", ";
    out += EnumNames<E>::kValues[i].name;
  }
  return out;
}

template <typename T>
std::vector<std::string> EnumNameVector() {
  std::vector<std::string> out;
  for (const auto& entry : EnumNames<T>::kValues) out.emplace_back(entry.name);
  return out;
}

// A struct with a field list: a section when it is the member of another.
template <typename T>
concept HasFields = requires(T& t) {
  std::remove_const_t<T>::Fields(t, [](const Field&, auto&) {});
};

namespace schema_internal {

template <typename T>
struct IsVector : std::false_type {};
template <typename E>
struct IsVector<std::vector<E>> : std::true_type {};
template <typename T>
struct IsArray : std::false_type {};
template <typename E, std::size_t N>
struct IsArray<std::array<E, N>> : std::true_type {};
template <typename T>
struct IsOptional : std::false_type {};
template <typename E>
struct IsOptional<std::optional<E>> : std::true_type {};

inline std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.15g", v);
  return text;
}

inline std::string Range(const Field& f) {
  // Appended piece by piece: GCC 12 warns (-Wrestrict) on "literal" + a temporary string here.
  std::string out;
  if (f.min == -kUnbounded && f.max == kUnbounded) return out;
  if (f.max == kUnbounded) {
    out = f.min == kAboveZero ? "> 0" : ">= ";
    if (f.min != kAboveZero) out += Number(f.min);
  } else if (f.min == -kUnbounded) {
    out = "<= ";
    out += Number(f.max);
  } else {
    out = f.min == kAboveZero ? "(0" : "[";
    if (f.min != kAboveZero) out += Number(f.min);
    out += ", ";
    out += Number(f.max);
    out += "]";
  }
  return out;
}

// The range column of a field of type T: its bounds for numbers, its names for an enum.
template <typename T>
std::string RangeOf(const Field& f) {
  if constexpr (std::is_enum_v<T>) {
    return EnumNameList<T>();
  } else if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) {
    return "";
  } else if constexpr (std::is_arithmetic_v<T>) {
    return Range(f);
  } else if constexpr (IsOptional<T>::value || IsVector<T>::value || IsArray<T>::value) {
    return RangeOf<typename T::value_type>(f);
  } else {
    return "";
  }
}

// The number or numbers of a value, checked against the field's range.
template <typename T>
bool InRange(const Field& f, const T& v, const std::string& name, std::string* why) {
  if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string> || std::is_enum_v<T>) {
    return true;
  } else if constexpr (std::is_arithmetic_v<T>) {
    const double d = static_cast<double>(v);
    if (std::is_floating_point_v<T> && !std::isfinite(d)) return CheckFailed(why, name + " must be finite");
    if (d < f.min || d > f.max) {
      const std::string range = Range(f);
      return CheckFailed(
          why, name + " must be " + (range[0] == '[' || range[0] == '(' ? "in " : "") + range + ", got " + Number(d));
    }
    return true;
  } else if constexpr (IsOptional<T>::value) {
    return !v || InRange(f, *v, name, why);
  } else if constexpr (IsVector<T>::value || IsArray<T>::value) {
    for (const auto& e : v) {
      if (!InRange(f, e, name, why)) return false;
    }
    return true;
  } else {
    return true;  // a section: its own Check() does its fields
  }
}

template <typename T>
std::string Shown(const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_enum_v<T>) {
    return std::string("\"") + EnumName(v) + "\"";
  } else if constexpr (std::is_arithmetic_v<T>) {
    return Number(static_cast<double>(v));
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "\"" + v + "\"";
  } else if constexpr (IsOptional<T>::value) {
    return v ? Shown(*v) : "null";
  } else {
    std::string out = "[";
    for (const auto& e : v) out += (out.size() > 1 ? ", " : "") + Shown(e);
    return out + "]";
  }
}

}  // namespace schema_internal

namespace schema_internal {
// Converts to any member type; declared only, for the unevaluated brace-initializations below.
struct AnyMember {
  template <typename T>
  operator T() const;
};
template <typename T, std::size_t... I>
constexpr bool BracesTake(std::index_sequence<I...>) {
  return requires { T{(void(I), AnyMember{})...}; };
}
}  // namespace schema_internal

// The number of members of an aggregate (the most initializers its braces take): a test compares it
// with the fields Fields() visits, so that a member added to a struct and not to its list is caught.
template <typename T, std::size_t N = 0>
constexpr std::size_t MemberCount() {
  if constexpr (!schema_internal::BracesTake<T>(std::make_index_sequence<N + 1>{})) {
    return N;
  } else {
    return MemberCount<T, N + 1>();
  }
}

// How many fields Fields() visits (a section counts as one).
template <HasFields T>
std::size_t FieldCount() {
  std::size_t n = 0;
  T t{};
  T::Fields(t, [&](const Field&, auto&) { ++n; });
  return n;
}

// How a field of type T is bounded, as the README and --help say it: "[0, 15]", "> 0", "sgm or mgm"
// (an enum's names), "" for none.
template <typename T>
std::string FieldRangeText(const Field& f) {
  return schema_internal::RangeOf<T>(f);
}

// The range of every number field of `o` (sections are left to their own Check()), each message
// naming `prefix` + the key: "matching.p1 must be >= 0, got -1".
template <HasFields T>
bool CheckFieldRanges(const T& o, std::string* why, const std::string& prefix = "") {
  bool ok = true;
  T::Fields(o, [&](const Field& f, const auto& v) {
    if (ok) ok = schema_internal::InRange(f, v, prefix + f.key, why);
  });
  return ok;
}

// The rows "| `prefix.key` | default | unit | range | meaning |" of a Markdown table of every field of
// `defaults`, sections flattened into dotted keys.
template <HasFields T>
void AppendFieldTable(const T& defaults, const std::string& prefix, std::string* out) {
  T::Fields(defaults, [&](const Field& f, const auto& v) {
    using V = std::remove_cvref_t<decltype(v)>;
    if constexpr (HasFields<V>) {
      AppendFieldTable(v, prefix + f.key + ".", out);
    } else {
      std::string help = f.help;
      for (std::size_t i = help.find('|'); i != std::string::npos; i = help.find('|', i + 2)) help.replace(i, 1, "\\|");
      *out += "| `" + prefix + f.key + "` | " + schema_internal::Shown(v) + " | " + f.unit + " | " +
              schema_internal::RangeOf<V>(f) + " | " + help + " |\n";
    }
  });
}

template <HasFields T>
std::string FieldTable(const T& defaults) {
  std::string out = "| key | default | unit | range | meaning |\n|---|---|---|---|---|\n";
  AppendFieldTable(defaults, "", &out);
  return out;
}

}  // namespace satstereo
