#pragma once

// Large buffers on transparent huge pages. A fresh page costs a fault when first touched, and on a
// virtual machine a fault costs microseconds: a buffer of 18 MB takes 4,600 of them in 4 KiB pages,
// 9 in 2 MiB ones. Linux gives huge pages to the ranges a process asks for (MADV_HUGEPAGE) when
// /sys/kernel/mm/transparent_hugepage/enabled is "madvise" (Debian's default) or "always".

#include <cstddef>
#include <vector>

namespace satstereo {

// Asks for huge pages over the whole pages of [data, data + bytes) when it spans at least 4 MiB; a
// no-op where the system has no such advice. Call it before the buffer is first touched.
void AdviseHugePages(void* data, std::size_t bytes);

// v.resize(n), its new storage on huge pages when it is large: the storage is reserved (mapped, not
// touched), advised, then filled.
template <typename T>
void ResizeOnHugePages(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) {
    v.reserve(n);
    AdviseHugePages(v.data(), n * sizeof(T));
  }
  v.resize(n);
}

}  // namespace satstereo
