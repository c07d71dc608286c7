#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>

namespace satstereo {

// A non-owning view of a 2-D single-channel image: pixel (x, y) = (col, row) is at
// data[y * stride + x]. The stride is in elements, not bytes, and may exceed the width.
template <typename T>
struct ImageView {
  T* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;

  ImageView() = default;
  ImageView(T* data_, int width_, int height_, std::ptrdiff_t stride_)
      : data(data_), width(width_), height(height_), stride(stride_) {}
  ImageView(T* data_, int width_, int height_) : ImageView(data_, width_, height_, width_) {}
  // A view of mutable pixels converts to a view of const pixels.
  template <typename U, typename = std::enable_if_t<std::is_same_v<const U, T>>>
  ImageView(const ImageView<U>& other)  // NOLINT(google-explicit-constructor)
      : data(other.data), width(other.width), height(other.height), stride(other.stride) {}

  bool empty() const { return width <= 0 || height <= 0; }
  T* row(int y) const {
    assert(y >= 0 && y < height);
    return data + y * stride;
  }
  T& operator()(int x, int y) const {
    assert(x >= 0 && x < width && y >= 0 && y < height);
    return data[y * stride + x];
  }
  // The sub-rectangle [x0, x0 + w) x [y0, y0 + h); it must lie inside this view.
  ImageView Crop(int x0, int y0, int w, int h) const {
    assert(x0 >= 0 && y0 >= 0 && w >= 0 && h >= 0 && x0 + w <= width && y0 + h <= height);
    return ImageView(data + y0 * stride + x0, w, h, stride);
  }
};

namespace internal {
// 64-byte aligned allocation (a cache line and an AVX-512 register). Throws Error(kOutOfMemoryBudget)
// when the allocation fails and Error(kInvalidInput) for negative or absurd sizes.
void* AllocateImageBuffer(std::size_t bytes);
void FreeImageBuffer(void* pointer);
// Validates a width x height image of element_size bytes and returns its row stride in elements,
// rounded up so that every row starts on a 64-byte boundary.
std::ptrdiff_t AlignedStride(int width, int height, std::size_t element_size);
}  // namespace internal

// An owning image whose buffer and rows are 64-byte aligned. Movable, not copyable (copies of large
// rasters should be explicit: use Clone()).
template <typename T>
class Image {
  static_assert(std::is_trivially_copyable_v<T>, "Image<T> holds plain pixel types");

 public:
  Image() = default;
  Image(int width, int height) { Reset(width, height); }
  Image(int width, int height, const T& value) : Image(width, height) { Fill(value); }

  Image(Image&& other) noexcept { *this = std::move(other); }
  Image& operator=(Image&& other) noexcept {
    buffer_ = std::move(other.buffer_);
    width_ = std::exchange(other.width_, 0);
    height_ = std::exchange(other.height_, 0);
    stride_ = std::exchange(other.stride_, 0);
    return *this;
  }
  Image(const Image&) = delete;
  Image& operator=(const Image&) = delete;

  // Reallocates (contents are uninitialized).
  void Reset(int width, int height) {
    const std::ptrdiff_t stride = internal::AlignedStride(width, height, sizeof(T));
    const std::size_t bytes = static_cast<std::size_t>(stride) * static_cast<std::size_t>(height) * sizeof(T);
    buffer_.reset(static_cast<T*>(internal::AllocateImageBuffer(bytes)));
    width_ = width;
    height_ = height;
    stride_ = stride;
  }

  void Fill(const T& value) {
    for (int y = 0; y < height_; ++y) {
      T* r = row(y);
      for (int x = 0; x < width_; ++x) r[x] = value;
    }
  }

  Image Clone() const {
    Image copy(width_, height_);
    for (int y = 0; y < height_; ++y) {
      const T* src = row(y);
      T* dst = copy.row(y);
      for (int x = 0; x < width_; ++x) dst[x] = src[x];
    }
    return copy;
  }

  int width() const { return width_; }
  int height() const { return height_; }
  std::ptrdiff_t stride() const { return stride_; }
  bool empty() const { return width_ <= 0 || height_ <= 0; }
  T* data() { return buffer_.get(); }
  const T* data() const { return buffer_.get(); }
  T* row(int y) { return buffer_.get() + y * stride_; }
  const T* row(int y) const { return buffer_.get() + y * stride_; }
  T& operator()(int x, int y) {
    assert(x >= 0 && x < width_ && y >= 0 && y < height_);
    return buffer_.get()[y * stride_ + x];
  }
  const T& operator()(int x, int y) const {
    assert(x >= 0 && x < width_ && y >= 0 && y < height_);
    return buffer_.get()[y * stride_ + x];
  }

  ImageView<T> view() { return ImageView<T>(buffer_.get(), width_, height_, stride_); }
  ImageView<const T> view() const { return ImageView<const T>(buffer_.get(), width_, height_, stride_); }

 private:
  struct Deleter {
    void operator()(T* p) const { internal::FreeImageBuffer(p); }
  };
  std::unique_ptr<T, Deleter> buffer_;
  int width_ = 0;
  int height_ = 0;
  std::ptrdiff_t stride_ = 0;
};

}  // namespace satstereo
