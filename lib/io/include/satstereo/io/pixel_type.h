#pragma once

#include <cstddef>
#include <cstdint>

#include "satstereo/core/schema.h"

namespace satstereo {

// Raster sample types satstereo reads and writes without conversion.
enum class PixelType { kUInt8, kUInt16, kInt16, kUInt32, kInt32, kFloat32, kFloat64 };

// "UInt8", "UInt16", ...: GDAL's names (Byte -> UInt8), EnumName(type).
template <>
struct EnumNames<PixelType> {
  static constexpr EnumEntry<PixelType> kValues[] = {{PixelType::kUInt8, "UInt8"},    {PixelType::kUInt16, "UInt16"},
                                                     {PixelType::kInt16, "Int16"},    {PixelType::kUInt32, "UInt32"},
                                                     {PixelType::kInt32, "Int32"},    {PixelType::kFloat32, "Float32"},
                                                     {PixelType::kFloat64, "Float64"}};
};
std::size_t PixelTypeSize(PixelType type);
bool IsFloatingPoint(PixelType type);

template <typename T>
constexpr PixelType PixelTypeOf();
template <>
constexpr PixelType PixelTypeOf<std::uint8_t>() {
  return PixelType::kUInt8;
}
template <>
constexpr PixelType PixelTypeOf<std::uint16_t>() {
  return PixelType::kUInt16;
}
template <>
constexpr PixelType PixelTypeOf<std::int16_t>() {
  return PixelType::kInt16;
}
template <>
constexpr PixelType PixelTypeOf<std::uint32_t>() {
  return PixelType::kUInt32;
}
template <>
constexpr PixelType PixelTypeOf<std::int32_t>() {
  return PixelType::kInt32;
}
template <>
constexpr PixelType PixelTypeOf<float>() {
  return PixelType::kFloat32;
}
template <>
constexpr PixelType PixelTypeOf<double>() {
  return PixelType::kFloat64;
}

}  // namespace satstereo
