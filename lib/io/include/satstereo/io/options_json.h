#pragma once

// Any struct with a field list (core/schema.h) as a JSON object: every field written, keys read
// strictly. Two readings:
// - options (ReadOptionsJson): an absent key keeps the value the struct already holds (so a partial
//   block keeps its caller's defaults); null is "unset" for an optional member only;
// - records (ReadRecordJson: a plan, a job's status, a summary), files of a versioned format: every
//   key must be there, and null is NaN for a number (JSON has no NaN; it is written as null).
// Either way an unknown key, a wrong type, or a number that does not fit its member (no wrap-around,
// no fraction dropped, no boolean taken for 1) is an Error(kInvalidInput) naming the source and the
// dotted key. Value ranges are Check()'s, once everything is merged.
//
// Besides numbers, booleans, strings, enums and sections, a field may be a list (std::vector,
// std::array) of any of them, a std::map from names, or a std::tie of members written as one list
// ("height_range": [min_h, max_h]). A map by number (label code, threshold) and a WhenSet() field are
// written only (eval's reports), not read.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <tuple>
#include <type_traits>

#include "satstereo/core/abbreviated.h"
#include "satstereo/core/error.h"
#include "satstereo/core/schema.h"

namespace satstereo {

namespace options_json_internal {

using schema_internal::IsArray;
using schema_internal::IsOptional;
using schema_internal::IsVector;

template <typename T>
struct IsTuple : std::false_type {};
template <typename... E>
struct IsTuple<std::tuple<E...>> : std::true_type {};
template <typename T>
struct IsMap : std::false_type {};
template <typename V>
struct IsMap<std::map<std::string, V>> : std::true_type {};
// A map by number (a label code, a threshold): its keys written as text ("6", "0.5"; KeyText).
template <typename T>
struct IsNumberKeyedMap : std::false_type {};
template <typename K, typename V>
requires std::is_arithmetic_v<K>
struct IsNumberKeyedMap<std::map<K, V>> : std::true_type {
};

template <typename K>
std::string KeyText(const K& key) {
  if constexpr (std::is_same_v<K, std::string>) {
    return key;
  } else if constexpr (std::is_floating_point_v<K>) {
    char text[32];
    std::snprintf(text, sizeof(text), "%g", static_cast<double>(key));
    return text;
  } else {
    return std::to_string(static_cast<long long>(key));
  }
}

// An unset optional, an empty map or list (what Field::omit_unset leaves out).
template <typename T>
bool IsUnset(const T& v) {
  if constexpr (IsOptional<T>::value) {
    return !v.has_value();
  } else if constexpr (IsMap<T>::value || IsNumberKeyedMap<T>::value || IsVector<T>::value) {
    return v.empty();
  } else {
    return false;
  }
}

struct ReadMode {
  bool every_key;    // an absent key is an error (records), else it keeps the member's value (options)
  bool null_is_nan;  // null reads as NaN into a floating-point member (records)
};
inline constexpr ReadMode kOptionsMode{false, false};
inline constexpr ReadMode kRecordMode{true, true};

template <HasFields T>
void ReadFields(const nlohmann::json& object, T* out, const std::string& path, const std::string& source,
                ReadMode mode);

// Where a nested record's messages point: its dotted name and file.
struct Place {
  const std::string& name;
  const std::string& source;
  ReadMode mode;
};

inline std::string Shown(const nlohmann::json& j) { return Abbreviated(j.dump(), 40); }

// False with *why ("must be ..., got ...") when `j` is not a T. A section inside a list throws itself,
// naming `at`.
template <typename T>
bool Convert(const nlohmann::json& j, T* out, std::string* why, const Place& at) {
  if constexpr (HasFields<T>) {
    ReadFields(j, out, at.name, at.source, at.mode);
  } else if constexpr (IsOptional<T>::value) {  // inside a list: null is unset
    if (j.is_null()) {
      out->reset();
      return true;
    }
    typename T::value_type v{};
    if (!Convert(j, &v, why, at)) return false;
    *out = std::move(v);
  } else if constexpr (IsTuple<T>::value) {
    constexpr std::size_t n = std::tuple_size_v<T>;
    if (!j.is_array() || j.size() != n) {
      return CheckFailed(why, "must be a list of " + std::to_string(n) + ", got " + Shown(j));
    }
    bool ok = true;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((ok = ok &&
             [&] {
               std::remove_cvref_t<std::tuple_element_t<I, T>> v{};
               std::string sub;
               if (!Convert(j[I], &v, &sub, at)) return CheckFailed(why, "[" + std::to_string(I) + "] " + sub);
               std::get<I>(*out) = v;
               return true;
             }()),
       ...);
    }
    (std::make_index_sequence<n>{});
    return ok;
  } else if constexpr (IsMap<T>::value) {
    if (!j.is_object()) return CheckFailed(why, "must be an object, got " + Shown(j));
    out->clear();
    for (const auto& [key, value] : j.items()) {
      std::string sub;
      if (!Convert(value, &(*out)[key], &sub, at)) return CheckFailed(why, "[\"" + Abbreviated(key) + "\"] " + sub);
    }
  } else if constexpr (std::is_same_v<T, bool>) {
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
    if (at.mode.null_is_nan && j.is_null()) {
      *out = std::numeric_limits<T>::quiet_NaN();
      return true;
    }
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
  } else if constexpr (std::is_class_v<T> && !IsArray<T>::value && !IsVector<T>::value) {
    // A type with nlohmann's from_json of its own (a CRS, a pair of a plan, ...).
    try {
      *out = j.get<T>();
    } catch (const nlohmann::json::exception& e) {
      return CheckFailed(why, std::string("is malformed (") + e.what() + ")");
    }
  } else if constexpr (IsArray<T>::value) {
    if (!j.is_array() || j.size() != std::tuple_size_v<T>) {
      return CheckFailed(why, "must be a list of " + std::to_string(std::tuple_size_v<T>) + ", got " + Shown(j));
    }
    for (std::size_t i = 0; i < j.size(); ++i) {
      std::string sub;
      const std::string name = at.name + "[" + std::to_string(i) + "]";
      if (!Convert(j[i], &(*out)[i], &sub, Place{name, at.source, at.mode})) {
        return CheckFailed(why, "[" + std::to_string(i) + "] " + sub);
      }
    }
  } else {
    static_assert(IsVector<T>::value, "a type the option structs do not hold");
    if (!j.is_array()) return CheckFailed(why, "must be a list, got " + Shown(j));
    out->assign(j.size(), typename T::value_type{});
    for (std::size_t i = 0; i < j.size(); ++i) {
      std::string sub;
      const std::string name = at.name + "[" + std::to_string(i) + "]";
      if (!Convert(j[i], &(*out)[i], &sub, Place{name, at.source, at.mode})) {
        return CheckFailed(why, "[" + std::to_string(i) + "] " + sub);
      }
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
    T::Fields(v, [&](const Field& f, const auto& member) {
      if (!f.omit_unset || !IsUnset(member)) j[f.key] = ToJson(member);
    });
    return j;
  } else if constexpr (IsTuple<T>::value) {
    nlohmann::json j = nlohmann::json::array();
    std::apply([&](const auto&... e) { (j.push_back(ToJson(e)), ...); }, v);
    return j;
  } else if constexpr (IsMap<T>::value || IsNumberKeyedMap<T>::value) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [key, value] : v) j[KeyText(key)] = ToJson(value);
    return j;
  } else if constexpr (IsVector<T>::value || IsArray<T>::value) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& e : v) j.push_back(ToJson(e));
    return j;
  } else if constexpr (std::is_floating_point_v<T>) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  } else {
    return v;
  }
}

template <HasFields T>
void ReadFields(const nlohmann::json& object, T* out, const std::string& path, const std::string& source,
                ReadMode mode) {
  const auto name = [&](const std::string& key) { return path.empty() ? key : path + "." + key; };
  const auto fail = [&](const std::string& what) { throw Error(ErrorCategory::kInvalidInput, source + ": " + what); };
  if (!object.is_object()) {
    fail(!path.empty()    ? path + " must be an object"
         : mode.every_key ? "not a JSON object"
                          : "the configuration must be a JSON object");
  }
  std::set<std::string> known;
  T::Fields(*out, [&](const Field& f, auto& member) {
    using M = std::remove_cvref_t<decltype(member)>;
    known.insert(f.key);
    if (!object.contains(f.key)) {
      if (mode.every_key) fail("no key \"" + name(f.key) + "\"");
      return;
    }
    const nlohmann::json& value = object.at(f.key);
    const std::string key = name(f.key);
    std::string why;
    if constexpr (HasFields<M>) {
      ReadFields(value, &member, key, source, mode);
    } else if constexpr (IsOptional<M>::value) {
      if (value.is_null()) return;
      typename M::value_type v{};
      if (!Convert(value, &v, &why, Place{key, source, mode})) fail(key + " " + why);
      member = v;
    } else if constexpr (IsTuple<M>::value) {
      if (!Convert(value, &member, &why, Place{key, source, mode})) fail(key + " " + why);
    } else {
      M v{};
      if (!Convert(value, &v, &why, Place{key, source, mode})) fail(key + " " + why);
      member = std::move(v);
    }
  });
  for (const auto& [key, value] : object.items()) {
    if (known.count(key)) continue;
    if (mode.every_key) fail("unknown key \"" + Abbreviated(name(key)) + "\"");
    fail("unknown key \"" + Abbreviated(name(key)) + "\" (README: the table of configuration keys)");
  }
}

}  // namespace options_json_internal

// Reads `object` into *options. `path` is the dotted name of the object ("" at the top), `source`
// the file (or other origin) the messages name.
template <HasFields T>
void ReadOptionsJson(const nlohmann::json& object, T* options, const std::string& path, const std::string& source) {
  options_json_internal::ReadFields(object, options, path, source, options_json_internal::kOptionsMode);
}

// Reads a record of a versioned file: every key of *record's list, no other (see above).
template <HasFields T>
void ReadRecordJson(const nlohmann::json& object, T* record, const std::string& path, const std::string& source) {
  options_json_internal::ReadFields(object, record, path, source, options_json_internal::kRecordMode);
}

// Every field of `options`, sections as objects, enums by name, unset optionals as null.
template <HasFields T>
nlohmann::json OptionsToJson(const T& options) {
  return options_json_internal::ToJson(options);
}

// A record as ReadRecordJson reads it: NaN as null.
template <HasFields T>
nlohmann::json RecordToJson(const T& record) {
  return options_json_internal::ToJson(record);
}

}  // namespace satstereo
