#pragma once

// Command-line flags from an option struct's field list (core/schema.h): "--" + the key with dashes
// (and the field's other name, if it has one), its help with unit and range, its default shown.
// Booleans are flags (a default-true one takes --key=false, or its second name's negation); enums
// take their names; numbers are checked by the struct's Check() once the command has parsed them.

#include <CLI/CLI.hpp>
#include <functional>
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

// FlagKey and the field's second name, "--PREFIXname" (or "!--PREFIXname").
inline std::string FlagNames(const Field& f, const std::string& prefix) {
  const std::string name = FlagKey(f, prefix);
  if (!f.flag) return name;
  const bool negation = f.flag[0] == '!';
  return name + "," + (negation ? "!--" : "--") + prefix + (f.flag + (negation ? 1 : 0));
}

// Adds a flag for every field of *options that `exposed` accepts (by key), named after `prefix`
// ("wls-": --wls-lambda); they write into *options.
template <HasFields T>
void AddOptionFlags(CLI::App* command, T* options, const std::function<bool(const char* key)>& exposed,
                    const std::string& prefix = "") {
  T::Fields(*options, [&](const Field& f, auto& member) {
    using M = std::remove_cvref_t<decltype(member)>;
    if (!exposed(f.key)) return;
    std::string help = f.help;
    const std::string range = FieldRangeText<M>(f);
    // The unit and the range after the help: "(px, [0, 15])"; an enum's names are in its flag's type.
    std::string unit_range = f.unit;
    if (!range.empty() && !std::is_enum_v<M>) unit_range += (unit_range.empty() ? "" : ", ") + range;
    if (!unit_range.empty()) help += " (" + unit_range + ")";
    if constexpr (std::is_same_v<M, bool>) {
      help += member ? " (default: on)" : " (default: off)";
      if (f.flag != nullptr && f.flag[0] == '!') {
        // The negation as a flag of its own: as an alias ("--a,!--b") CLI11's help printed
        // "--b{false}".
        const std::string key = FlagKey(f, prefix);
        command->add_flag(key, member, help)->capture_default_str();
        bool* target = &member;
        command->add_flag_callback(
            "--" + prefix + (f.flag + 1), [target] { *target = false; }, "the same as " + key + "=false");
      } else {
        command->add_flag(FlagNames(f, prefix), member, help)->capture_default_str();
      }
    } else if constexpr (std::is_enum_v<M>) {
      M* target = &member;
      command
          ->add_option_function<std::string>(
              FlagNames(f, prefix), [target](const std::string& name) { EnumFromName(name, target); }, help)
          ->check(CLI::IsMember(EnumNameVector<M>()))
          ->default_str(EnumName(member));
    } else if constexpr (std::is_arithmetic_v<M> || std::is_same_v<M, std::string> ||
                         std::is_same_v<M, std::vector<double>> || std::is_same_v<M, std::vector<int>>) {
      command->add_option(FlagNames(f, prefix), member, help)->capture_default_str();
    } else {
      // Optionals and label lists have no flag form here: the command leaves them out (`exposed`).
      throw std::logic_error(std::string("no command-line form for the field ") + f.key);
    }
  });
}

// Every field, named after `prefix`.
template <HasFields T>
void AddOptionFlags(CLI::App* command, T* options, const std::string& prefix) {
  const auto every = [](const char*) { return true; };
  AddOptionFlags(command, options, every, prefix);
}

}  // namespace satstereo::cli
