#include "satstereo/core/image.h"

#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <string>

#include "satstereo/core/byte_count.h"
#include "satstereo/core/error.h"
#include "satstereo/core/huge_pages.h"

namespace satstereo::internal {

namespace {
constexpr std::size_t kAlignment = 64;
// A single raster larger than this is certainly a corrupt header or a unit mistake, not a real
// request: refuse it with a clear message instead of letting the allocator take the machine down.
constexpr std::size_t kMaxImageBytes = std::size_t{1} << 40;  // 1 TiB
}  // namespace

std::ptrdiff_t AlignedStride(int width, int height, std::size_t element_size) {
  if (width < 0 || height < 0) {
    throw Error(ErrorCategory::kInvalidInput,
                "image size " + std::to_string(width) + " x " + std::to_string(height) + " is negative");
  }
  const std::size_t per_line = kAlignment / element_size > 0 ? kAlignment / element_size : 1;
  const std::size_t stride = (static_cast<std::size_t>(width) + per_line - 1) / per_line * per_line;
  if (height > 0 && stride > kMaxImageBytes / element_size / static_cast<std::size_t>(height)) {
    throw Error(ErrorCategory::kInvalidInput,
                "image size " + std::to_string(width) + " x " + std::to_string(height) + " is absurd (over 1 TiB)");
  }
  return static_cast<std::ptrdiff_t>(stride);
}

void* AllocateImageBuffer(std::size_t bytes) {
  if (bytes == 0) return nullptr;
  const std::size_t rounded = (bytes + kAlignment - 1) / kAlignment * kAlignment;
  void* pointer = std::aligned_alloc(kAlignment, rounded);
  if (pointer == nullptr) {
    throw Error(ErrorCategory::kOutOfMemoryBudget, "cannot allocate an image buffer of " + ByteCount(bytes));
  }
  AdviseHugePages(pointer, rounded);  // large rasters: first touch faults once per 2 MiB
  return pointer;
}

void FreeImageBuffer(void* pointer) { std::free(pointer); }

}  // namespace satstereo::internal
