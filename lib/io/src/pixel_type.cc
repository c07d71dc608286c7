#include "satstereo/io/pixel_type.h"

namespace satstereo {

static_assert(PixelTypeOf<std::uint8_t>() == PixelType::kUInt8 && PixelTypeOf<std::uint16_t>() == PixelType::kUInt16 &&
                  PixelTypeOf<std::int16_t>() == PixelType::kInt16 &&
                  PixelTypeOf<std::uint32_t>() == PixelType::kUInt32 &&
                  PixelTypeOf<std::int32_t>() == PixelType::kInt32 && PixelTypeOf<float>() == PixelType::kFloat32 &&
                  PixelTypeOf<double>() == PixelType::kFloat64,
              "PixelSampleTypes lists the sample types in the enum's order");

std::size_t PixelTypeSize(PixelType type) {
  switch (type) {
    case PixelType::kUInt8: return 1;
    case PixelType::kUInt16:
    case PixelType::kInt16: return 2;
    case PixelType::kUInt32:
    case PixelType::kInt32:
    case PixelType::kFloat32: return 4;
    case PixelType::kFloat64: return 8;
  }
  return 0;
}

bool IsFloatingPoint(PixelType type) { return type == PixelType::kFloat32 || type == PixelType::kFloat64; }

}  // namespace satstereo
