#pragma once

#include <cstddef>
#include <cstdint>
#include <tuple>
#include <type_traits>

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

// The C++ sample type of each PixelType, in the enum's order.
using PixelSampleTypes =
    std::tuple<std::uint8_t, std::uint16_t, std::int16_t, std::uint32_t, std::int32_t, float, double>;

// The PixelType of a C++ sample type; any other type does not compile.
template <typename T, std::size_t I = 0>
constexpr PixelType PixelTypeOf() {
  static_assert(I < std::tuple_size_v<PixelSampleTypes>, "not a raster sample type");
  if constexpr (std::is_same_v<T, std::tuple_element_t<I, PixelSampleTypes>>) {
    return static_cast<PixelType>(I);
  } else {
    return PixelTypeOf<T, I + 1>();
  }
}

}  // namespace satstereo
