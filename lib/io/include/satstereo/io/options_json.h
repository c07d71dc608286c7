#pragma once

// Any option struct with a field list (core/schema.h) as a JSON object: every field written, keys
// read strictly. An absent key keeps the value the struct already holds (so a partial block keeps
// its caller's defaults); an unknown key, a wrong type, or a number that does not fit its member
// (no wrap-around, no fraction dropped, no boolean taken for 1) is an Error(kInvalidInput) naming
// the source and the dotted key. Value ranges are Check()'s, once everything is merged.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <type_traits>

#include "satstereo/core/abbreviated.h"
#include "satstereo/core/error.h"
#include "satstereo/core/schema.h"

namespace satstereo {

namespace options_json_internal {

using schema_internal::IsArray;
using schema_internal::IsOptional;
using schema_internal::IsVector;

inline std::string Shown(const nlohmann::json& j) { return Abbreviated(j.dump(), 40); }

// False with *why ("must be ..., got ...") when `j` is not a T.
template <typename T>
bool Convert(const nlohmann::json& j, T* out, std::string* why) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) return CheckFailed(why, "must be true or false, got " + Shown(j));
    *out = j.get<bool>();
  } else if constexpr (std::is_enum_v<T>) {
    if (!j.is_string() || !EnumFromName(j.get<std::string>(), out)) {
      return CheckFailed(why, "must be " + EnumNameList<T>() + ", got " + Shown(j));
    }
  } else if constexpr (std::is_integral_v<T>) {
    if (!j.is_number_integer()) return CheckFailed(why, "must be a whole number, got " + Shown(j));
    const bool fits = j.is_number_unsigned() ? j.get<std::uint64_t>() <= std::uint64_t{std::numeric_limits<T>::max()}
                                             : j.get<std::int64_t>() >= std::int64_t{std::numeric_limits<T>::min()} &&
                                                   j.get<std::int64_t>() <= std::int64_t{std::numeric_limits<T>::max()};
    if (!fits) {
      return CheckFailed(why, "must be a whole number in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
                                  std::to_string(std::numeric_limits<T>::max()) + "], got " + Shown(j));
    }
    *out = static_cast<T>(j.is_number_unsigned() ? static_cast<std::int64_t>(j.get<std::uint64_t>())
                                                 : j.get<std::int64_t>());
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!j.is_number() || !std::isfinite(j.get<double>())) {
      return CheckFailed(why, "must be a finite number, got " + Shown(j));
    }
    *out = static_cast<T>(j.get<double>());
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string()) return CheckFailed(why, "must be a string, got " + Shown(j));
    *out = j.get<std::string>();
  } else if constexpr (std::is_same_v<T, std::vector<std::uint8_t>>) {
    // Label codes: a code outside 0 - 255 is named rather than wrapped to another label.
    if (!j.is_array()) return CheckFailed(why, "must be a list of label codes, got " + Shown(j));
    out->clear();
    for (const nlohmann::json& e : j) {
      if (!e.is_number_integer()) return CheckFailed(why, "holds " + Shown(e) + ", not a label code (0 - 255)");
      const std::int64_t code = e.is_number_unsigned()
                                    ? static_cast<std::int64_t>(std::min<std::uint64_t>(e.get<std::uint64_t>(), 256))
                                    : e.get<std::int64_t>();
      if (code < 0 || code > 255) return CheckFailed(why, "holds " + Shown(e) + ", not a label code (0 - 255)");
      out->push_back(static_cast<std::uint8_t>(code));
    }
  } else if constexpr (IsArray<T>::value) {
    if (!j.is_array() || j.size() != std::tuple_size_v<T>) {
      return CheckFailed(why, "must be a list of " + std::to_string(std::tuple_size_v<T>) + ", got " + Shown(j));
    }
    for (std::size_t i = 0; i < j.size(); ++i) {
      std::string sub;
      if (!Convert(j[i], &(*out)[i], &sub)) return CheckFailed(why, "[" + std::to_string(i) + "] " + sub);
    }
  } else {
    static_assert(IsVector<T>::value, "a type the option structs do not hold");
    if (!j.is_array()) return CheckFailed(why, "must be a list, got " + Shown(j));
    out->assign(j.size(), typename T::value_type{});
    for (std::size_t i = 0; i < j.size(); ++i) {
      std::string sub;
      if (!Convert(j[i], &(*out)[i], &sub)) return CheckFailed(why, "[" + std::to_string(i) + "] " + sub);
    }
  }
  return true;
}

template <typename T>
nlohmann::json ToJson(const T& v) {
  if constexpr (std::is_enum_v<T>) {
    return EnumName(v);
  } else if constexpr (IsOptional<T>::value) {
    return v ? ToJson(*v) : nlohmann::json(nullptr);
  } else if constexpr (HasFields<T>) {
    nlohmann::json j = nlohmann::json::object();
    T::Fields(v, [&](const Field& f, const auto& member) { j[f.key] = ToJson(member); });
    return j;
  } else {
    return v;
  }
}

}  // namespace options_json_internal

// Reads `object` into *options. `path` is the dotted name of the object ("" at the top), `source`
// the file (or other origin) the messages name.
template <HasFields T>
void ReadOptionsJson(const nlohmann::json& object, T* options, const std::string& path, const std::string& source) {
  const auto name = [&](const std::string& key) { return path.empty() ? key : path + "." + key; };
  const auto fail = [&](const std::string& what) { throw Error(ErrorCategory::kInvalidInput, source + ": " + what); };
  if (!object.is_object()) fail(path.empty() ? "the configuration must be a JSON object" : path + " must be an object");
  std::set<std::string> known;
  T::Fields(*options, [&](const Field& f, auto& member) {
    using M = std::remove_cvref_t<decltype(member)>;
    known.insert(f.key);
    if (!object.contains(f.key)) return;
    const nlohmann::json& value = object.at(f.key);
    if constexpr (HasFields<M>) {
      ReadOptionsJson(value, &member, name(f.key), source);
    } else if constexpr (options_json_internal::IsOptional<M>::value) {
      if (value.is_null()) return;
      typename M::value_type v{};
      std::string why;
      if (!options_json_internal::Convert(value, &v, &why)) fail(name(f.key) + " " + why);
      member = v;
    } else {
      M v{};
      std::string why;
      if (!options_json_internal::Convert(value, &v, &why)) fail(name(f.key) + " " + why);
      member = std::move(v);
    }
  });
  for (const auto& [key, value] : object.items()) {
    if (!known.count(key))
      fail("unknown key \"" + Abbreviated(name(key)) + "\" (README: the table of configuration keys)");
  }
}

// Every field of `options`, sections as objects, enums by name, unset optionals as null.
template <HasFields T>
nlohmann::json OptionsToJson(const T& options) {
  return options_json_internal::ToJson(options);
}

}  // namespace satstereo
