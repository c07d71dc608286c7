#pragma once

#include <cstddef>
#include <cstdint>

namespace satstereo {

// Raster sample types satstereo reads and writes without conversion.
enum class PixelType { kUInt8, kUInt16, kInt16, kUInt32, kInt32, kFloat32, kFloat64 };

const char* PixelTypeName(PixelType type);  // "UInt8", "UInt16", ... (GDAL's names, Byte -> UInt8)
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
