#pragma once

// Large scratch volumes (cost and path-sum volumes of a strip, hundreds of MB): mapped anonymously
// with transparent huge pages requested, so that first touch costs one fault per 2 MiB instead of one
// per 4 KiB (measured: page faults were a third of the matching time with malloc'd volumes).

#include <sys/mman.h>

#include <cstddef>
#include <new>

#include "satstereo/core/byte_count.h"
#include "satstereo/core/error.h"
#include "satstereo/core/huge_pages.h"

namespace satstereo::internal {

template <typename T>
class LargeBuffer {
 public:
  LargeBuffer() = default;
  explicit LargeBuffer(std::size_t count) { Reset(count); }
  ~LargeBuffer() { Release(); }
  LargeBuffer(const LargeBuffer&) = delete;
  LargeBuffer& operator=(const LargeBuffer&) = delete;

  // Grows to at least `count` elements (contents unspecified); never shrinks.
  void Reset(std::size_t count) {
    const std::size_t bytes = count * sizeof(T);
    if (bytes <= bytes_) return;
    Release();
    void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) {
      throw Error(ErrorCategory::kOutOfMemoryBudget, "cannot map " + ByteCount(bytes) + " for the matching volumes");
    }
    AdviseHugePages(p, bytes);
    data_ = static_cast<T*>(p);
    bytes_ = bytes;
  }
  T* get() const { return data_; }

 private:
  void Release() {
    if (data_ != nullptr) munmap(data_, bytes_);
    data_ = nullptr;
    bytes_ = 0;
  }
  T* data_ = nullptr;
  std::size_t bytes_ = 0;
};

}  // namespace satstereo::internal
