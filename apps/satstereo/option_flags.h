#pragma once

// Command-line flags from a struct's field list (core/schema.h): "--" + the prefix + the key with
// dashes, and the field's second name (Field::flag) if it has one: after the prefix, or as written
// when it starts with "--" (a short name for a field of a section: --max-pairs for
// selection.max_pairs). Each flag's help has the field's unit and range and its default. Booleans are
// flags (a default-true one takes --key=false, or its second name's negation "!name"); enums take
// their names; numbers are checked by the struct's Check() once the command has parsed them. A
// section's fields are flags too, after the section's key ("--matching-p2"), under its heading.

#include <CLI/CLI.hpp>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "satstereo/core/schema.h"

namespace satstereo::cli {

// "--PREFIXkey-with-dashes".
inline std::string FlagKey(const Field& f, const std::string& prefix) {
  std::string name = "--" + prefix + f.key;
  for (char& c : name) c = c == '_' ? '-' : c;
  return name;
}

// The field's second name as a flag ("--PREFIXname", or "--name" as written), without its "!".
inline std::string SecondFlag(const Field& f, const std::string& prefix) {
  const std::string name = f.flag[0] == '!' ? f.flag + 1 : f.flag;
  return name.starts_with("--") ? name : "--" + prefix + name;
}

// FlagKey and the field's second name (or "!" and it).
inline std::string FlagNames(const Field& f, const std::string& prefix) {
  const std::string name = FlagKey(f, prefix);
  if (!f.flag) return name;
  return name + "," + (f.flag[0] == '!' ? "!" : "") + SecondFlag(f, prefix);
}

// A flag of a field, by the field's dotted key ("matching.p2"): which fields the command line set.
struct FieldFlag {
  std::string key;
  CLI::Option* option;
};

namespace option_flags_internal {

template <typename T>
struct IsOptionalNumber : std::false_type {};
template <typename E>
requires(std::is_arithmetic_v<E> && !std::is_same_v<E, bool>) struct IsOptionalNumber<std::optional<E>>
    : std::true_type {
};
template <typename T>
struct IsOptionalArray : std::false_type {};
template <typename E, std::size_t N>
struct IsOptionalArray<std::optional<std::array<E, N>>> : std::true_type {};

// A number flag's value within its field's range, or a usage error naming the range: "must be in
// [0, 1000], got -1" (the struct's Check() would say the same, later and as an input error).
template <typename M>
CLI::Validator RangeCheck(const Field& f) {
  const double min = f.min, max = f.max;
  const std::string range = FieldRangeText<M>(f);
  return CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0') return "";  // not a number: the conversion says so
        const std::string bounds = range.empty()                        ? ""
                                   : range[0] == '[' || range[0] == '(' ? " in " + range
                                                                        : " " + range;
        if constexpr (std::is_integral_v<M>) {
          // Written as a whole number ("2e9" is not one), and one the field holds.
          char* int_end = nullptr;
          const long long n = std::strtoll(text.c_str(), &int_end, 10);
          const bool whole = *int_end == '\0' && n >= static_cast<long long>(std::numeric_limits<M>::min()) &&
                             static_cast<unsigned long long>(n) <= std::numeric_limits<M>::max();
          if (!whole || v < min || v > max) return "must be a whole number" + bounds + ", got " + text;
        } else {
          if (!std::isfinite(v)) return "must be a finite number" + bounds + ", got " + text;
          if (v < min || v > max) return "must be" + bounds + ", got " + text;
        }
        return "";
      },
      "");
}

inline std::string HelpOf(const Field& f, const std::string& range, bool is_enum) {
  std::string help = f.help;
  // The unit and the range after the help: "(px, [0, 15])"; an enum's names are in its flag's type.
  std::string unit_range = f.unit;
  if (!range.empty() && !is_enum) unit_range += (unit_range.empty() ? "" : ", ") + range;
  if (!unit_range.empty()) help += " (" + unit_range + ")";
  return help;
}

// The flags of one field; false for a type with no command-line form (the caller's `exposed` must
// leave it out).
template <typename M>
bool AddFieldFlag(CLI::App* command, const Field& f, M& member, const std::string& prefix,
                  std::vector<CLI::Option*>* added) {
  std::string help = HelpOf(f, FieldRangeText<M>(f), std::is_enum_v<M>);
  if constexpr (std::is_same_v<M, bool>) {
    help += member ? " (default: on)" : " (default: off)";
    if (f.flag != nullptr && f.flag[0] == '!') {
      // The negation as a flag of its own: as an alias ("--a,!--b") CLI11's help printed "--b{false}".
      const std::string key = FlagKey(f, prefix);
      added->push_back(command->add_flag(key, member, help)->capture_default_str());
      bool* target = &member;
      added->push_back(command->add_flag_callback(
          SecondFlag(f, prefix), [target] { *target = false; }, "the same as " + key + "=false"));
    } else {
      added->push_back(command->add_flag(FlagNames(f, prefix), member, help)->capture_default_str());
    }
  } else if constexpr (std::is_enum_v<M>) {
    M* target = &member;
    added->push_back(
        command
            ->add_option_function<std::string>(
                FlagNames(f, prefix), [target](const std::string& name) { EnumFromName(name, target); }, help)
            ->check(CLI::IsMember(EnumNameVector<M>()))
            ->default_str(EnumName(member)));
  } else if constexpr (std::is_arithmetic_v<M> || std::is_same_v<M, std::string> ||
                       std::is_same_v<M, std::vector<double>> || std::is_same_v<M, std::vector<int>> ||
                       std::is_same_v<M, std::vector<std::string>>) {
    CLI::Option* option = command->add_option(FlagNames(f, prefix), member, help)->capture_default_str();
    if constexpr (std::is_arithmetic_v<M>) {
      option->check(RangeCheck<M>(f));
    } else if constexpr (!std::is_same_v<M, std::string> && !std::is_same_v<M, std::vector<std::string>>) {
      option->check(RangeCheck<typename M::value_type>(f));
    }
    added->push_back(option);
  } else if constexpr (std::is_same_v<M, std::vector<std::uint8_t>>) {
    // Label codes: 0 - 255 each, named rather than wrapped.
    M* target = &member;
    std::string shown;
    for (const std::uint8_t code : member) shown += (shown.empty() ? "" : " ") + std::to_string(code);
    added->push_back(command
                         ->add_option_function<std::vector<int>>(
                             FlagNames(f, prefix),
                             [target](const std::vector<int>& codes) {
                               target->clear();
                               for (const int code : codes) target->push_back(static_cast<std::uint8_t>(code));
                             },
                             help)
                         ->check(CLI::Range(0, 255))
                         ->default_str(shown));
  } else if constexpr (IsOptionalNumber<M>::value) {
    // Unset unless given ("default: the plan's"); given, within the field's range.
    using V = typename M::value_type;
    M* target = &member;
    added->push_back(command
                         ->add_option_function<V>(
                             FlagNames(f, prefix), [target](const V& v) { *target = v; }, help)
                         ->check(RangeCheck<V>(f)));
  } else if constexpr (IsOptionalArray<M>::value) {
    using A = typename M::value_type;
    constexpr std::size_t n = std::tuple_size_v<A>;
    M* target = &member;
    added->push_back(command
                         ->add_option_function<std::vector<typename A::value_type>>(
                             FlagNames(f, prefix),
                             [target](const std::vector<typename A::value_type>& v) {
                               A a{};
                               for (std::size_t i = 0; i < n; ++i) a[i] = v[i];
                               *target = a;
                             },
                             help)
                         ->expected(static_cast<int>(n))
                         ->check(RangeCheck<typename A::value_type>(f)));
  } else {
    return false;
  }
  return true;
}

}  // namespace option_flags_internal

// Adds a flag for every field of *options (sections' fields under "KEY-" and "KEY.") whose dotted key
// `exposed` accepts; they write into *options. `flags` (optional) gets each flag with its key.
template <HasFields T>
void AddFieldFlags(CLI::App* command, T* options, const std::function<bool(const std::string& key)>& exposed,
                   const std::string& prefix = "", std::vector<FieldFlag>* flags = nullptr,
                   const std::string& path = "", const std::string& heading = "") {
  T::Fields(*options, [&](const Field& f, auto& member) {
    using M = std::remove_cvref_t<decltype(member)>;
    const std::string key = path + f.key;
    if (!exposed(key)) return;
    if constexpr (HasFields<M>) {
      std::string section = FlagKey(f, prefix).substr(2) + "-";
      std::string title = std::string(f.key) + " (" + f.help + ")";
      AddFieldFlags(command, &member, exposed, section, flags, key + ".", title);
    } else {
      std::vector<CLI::Option*> added;
      if (!option_flags_internal::AddFieldFlag(command, f, member, prefix, &added)) {
        throw std::logic_error("no command-line form for the field " + key);
      }
      for (CLI::Option* option : added) {
        if (!heading.empty()) option->group(heading);
        if (flags) flags->push_back({key, option});
      }
    }
  });
}

// The fields whose flags were given, their values taken from `values` (the JSON of the struct the
// flags wrote): an object of those keys, nested as ReadOptionsJson reads them, that overrides a
// configuration read from a file.
inline nlohmann::json GivenFields(const nlohmann::json& values, const std::vector<FieldFlag>& flags) {
  nlohmann::json patch = nlohmann::json::object();
  for (const FieldFlag& flag : flags) {
    if (flag.option->count() == 0) continue;
    std::string pointer = "/" + flag.key;
    for (char& c : pointer) c = c == '.' ? '/' : c;
    const nlohmann::json::json_pointer at(pointer);
    patch[at] = values.at(at);
  }
  return patch;
}

// Adds a flag for every field of *options that `exposed` accepts (by key), named after `prefix`
// ("wls-": --wls-lambda); they write into *options.
template <HasFields T>
void AddOptionFlags(CLI::App* command, T* options, const std::function<bool(const char* key)>& exposed,
                    const std::string& prefix = "") {
  AddFieldFlags(
      command, options, [&](const std::string& key) { return exposed(key.c_str()); }, prefix);
}

// Every field, named after `prefix`.
template <HasFields T>
void AddOptionFlags(CLI::App* command, T* options, const std::string& prefix) {
  AddFieldFlags(
      command, options, [](const std::string&) { return true; }, prefix);
}

}  // namespace satstereo::cli
