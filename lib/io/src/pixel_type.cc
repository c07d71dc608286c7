#include "satstereo/io/pixel_type.h"

namespace satstereo {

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
