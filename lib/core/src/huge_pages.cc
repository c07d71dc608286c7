#include "satstereo/core/huge_pages.h"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace satstereo {

void AdviseHugePages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::size_t kThreshold = std::size_t{4} << 20;
  constexpr std::uintptr_t kPage = 4096;
  if (data == nullptr || bytes < kThreshold) return;
  // madvise takes whole pages; the kernel then backs the 2 MiB-aligned parts with huge pages.
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(data) + kPage - 1) / kPage * kPage;
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) / kPage * kPage;
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // a hint: may be refused
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace satstereo
