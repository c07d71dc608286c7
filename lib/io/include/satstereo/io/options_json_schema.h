#pragma once

// A JSON Schema (draft 2020-12) of an option struct, from its one field list (core/schema.h): the
// document options_json.h reads, with every key's type, range, unit and meaning, sections as nested
// objects and no other key allowed. Editors complete and check configuration files with it.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>

#include "satstereo/core/schema.h"

namespace satstereo {

namespace options_json_schema_internal {

using schema_internal::IsArray;
using schema_internal::IsOptional;
using schema_internal::IsVector;

// The bounds of a number field (none where the field list has none; "> 0" as exclusiveMinimum 0).
inline void AddBounds(const Field& f, nlohmann::json* s) {
  if (f.min == kAboveZero) {
    (*s)["exclusiveMinimum"] = 0;
  } else if (f.min != -kUnbounded && !(f.min == 0 && f.max == 0)) {
    (*s)["minimum"] = f.min;
  }
  if (f.max != kUnbounded && !(f.min == 0 && f.max == 0)) (*s)["maximum"] = f.max;
}

template <typename T>
nlohmann::json SchemaOf(const Field& f) {
  nlohmann::json s = nlohmann::json::object();
  if constexpr (std::is_same_v<T, bool>) {
    s["type"] = "boolean";
  } else if constexpr (std::is_enum_v<T>) {
    s["type"] = "string";
    s["enum"] = EnumNameVector<T>();
  } else if constexpr (std::is_integral_v<T>) {
    s["type"] = "integer";
    AddBounds(f, &s);
  } else if constexpr (std::is_floating_point_v<T>) {
    s["type"] = "number";
    AddBounds(f, &s);
  } else if constexpr (std::is_same_v<T, std::string>) {
    s["type"] = "string";
  } else if constexpr (IsOptional<T>::value) {
    s["anyOf"] = {SchemaOf<typename T::value_type>(f), {{"type", "null"}}};
  } else if constexpr (std::is_same_v<T, std::vector<std::uint8_t>>) {
    s = {{"type", "array"}, {"items", {{"type", "integer"}, {"minimum", 0}, {"maximum", 255}}}};
  } else if constexpr (IsArray<T>::value) {
    s = {{"type", "array"},
         {"items", SchemaOf<typename T::value_type>(f)},
         {"minItems", std::tuple_size_v<T>},
         {"maxItems", std::tuple_size_v<T>}};
  } else {
    static_assert(IsVector<T>::value, "a type the option structs do not hold");
    s = {{"type", "array"}, {"items", SchemaOf<typename T::value_type>(f)}};
  }
  return s;
}

template <HasFields T>
nlohmann::json ObjectSchema(const T& defaults, const nlohmann::json& values) {
  nlohmann::json properties = nlohmann::json::object();
  T::Fields(defaults, [&](const Field& f, const auto& member) {
    using M = std::remove_cvref_t<decltype(member)>;
    nlohmann::json p;
    if constexpr (HasFields<M>) {
      p = ObjectSchema(member, values.at(f.key));
    } else {
      p = SchemaOf<M>(f);
      p["default"] = values.at(f.key);
    }
    std::string description = f.help;
    if (*f.unit != '\0') description += std::string(" [") + f.unit + "]";
    p["description"] = description;
    properties[f.key] = std::move(p);
  });
  return {{"type", "object"}, {"properties", properties}, {"additionalProperties", false}};
}

}  // namespace options_json_schema_internal

// The schema of T's JSON (OptionsToJson / ReadOptionsJson): `title` names it; `values` is T's JSON at
// its defaults (OptionsToJson(T{})), for the keys' defaults.
template <HasFields T>
nlohmann::json OptionsJsonSchema(const std::string& title, const nlohmann::json& values) {
  nlohmann::json s = options_json_schema_internal::ObjectSchema(T{}, values);
  s["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  s["title"] = title;
  return s;
}

}  // namespace satstereo
