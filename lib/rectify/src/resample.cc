#include "satstereo/rectify/resample.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "satstereo/core/error.h"

namespace satstereo {

namespace {

// The window of the image that the crop's inverse map reaches, grown by `border` and clipped.
PixelWindow SourceWindow(const RasterDataset& image, const Eigen::Matrix3d& inverse, int width, int height,
                         int border) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (double u : {0.0, width - 1.0}) {
    for (double v : {0.0, height - 1.0}) {
      const Eigen::Vector3d p = inverse * Eigen::Vector3d(u, v, 1);
      x0 = std::min(x0, p.x());
      x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
    }
  }
  const int ax = std::clamp(static_cast<int>(std::floor(x0)) - border, 0, image.width());
  const int ay = std::clamp(static_cast<int>(std::floor(y0)) - border, 0, image.height());
  const int bx = std::clamp(static_cast<int>(std::ceil(x1)) + border + 1, 0, image.width());
  const int by = std::clamp(static_cast<int>(std::ceil(y1)) + border + 1, 0, image.height());
  return PixelWindow{ax, ay, bx - ax, by - ay};
}

double Keys(double t) {  // Keys' cubic convolution kernel, a = -0.5
  t = std::abs(t);
  if (t < 1) return (1.5 * t - 2.5) * t * t + 1;
  if (t < 2) return ((-0.5 * t + 2.5) * t - 4) * t + 2;
  return 0;
}

}  // namespace

Image<std::uint16_t> ResampleBicubic(const RasterDataset& image, const Eigen::Matrix3d& map, int width, int height,
                                     Image<std::uint8_t>* mask) {
  const PixelType type = image.pixel_type(1);
  if (type != PixelType::kUInt8 && type != PixelType::kUInt16) {
    throw Error(ErrorCategory::kInvalidInput, image.path() + ": rectification resamples 8- or 16-bit images only");
  }
  const Eigen::Matrix3d inverse = map.inverse();
  Image<std::uint16_t> out(width, height, 0);
  *mask = Image<std::uint8_t>(width, height, 0);
  const PixelWindow w = SourceWindow(image, inverse, width, height, 3);
  if (w.width < 4 || w.height < 4) return out;  // the crop misses the image
  const Image<std::uint16_t> source = image.ReadAs<std::uint16_t>(1, w);
#pragma omp parallel for schedule(static)
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const double x = inverse(0, 0) * u + inverse(0, 1) * v + inverse(0, 2) - w.x;
      const double y = inverse(1, 0) * u + inverse(1, 1) * v + inverse(1, 2) - w.y;
      const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
      // The whole 4 x 4 support inside the image (and so inside the window read).
      const int gx = ix + w.x, gy = iy + w.y;
      if (gx < 1 || gy < 1 || gx + 2 > image.width() - 1 || gy + 2 > image.height() - 1) continue;
      const double fx = x - ix, fy = y - iy;
      double wx[4], wy[4];
      for (int k = 0; k < 4; ++k) {
        wx[k] = Keys(fx - (k - 1));
        wy[k] = Keys(fy - (k - 1));
      }
      double value = 0;
      for (int r = 0; r < 4; ++r) {
        const std::uint16_t* row = source.row(iy - 1 + r) + ix - 1;
        value += wy[r] * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3]);
      }
      out(u, v) = static_cast<std::uint16_t>(std::clamp(std::lround(value), 0L, 65535L));
      (*mask)(u, v) = 255;
    }
  }
  return out;
}

Image<std::uint8_t> ResampleNearest(const RasterDataset& labels, const Eigen::Matrix3d& map, int width, int height) {
  if (labels.pixel_type(1) != PixelType::kUInt8) {
    throw Error(ErrorCategory::kInvalidInput, labels.path() + ": label images are UInt8");
  }
  const Eigen::Matrix3d inverse = map.inverse();
  Image<std::uint8_t> out(width, height, 65);
  const PixelWindow w = SourceWindow(labels, inverse, width, height, 1);
  if (w.width < 1 || w.height < 1) return out;
  const Image<std::uint8_t> source = labels.Read<std::uint8_t>(1, w);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const auto x = static_cast<int>(std::lround(inverse(0, 0) * u + inverse(0, 1) * v + inverse(0, 2))) - w.x;
      const auto y = static_cast<int>(std::lround(inverse(1, 0) * u + inverse(1, 1) * v + inverse(1, 2))) - w.y;
      if (x >= 0 && y >= 0 && x < w.width && y < w.height) out(u, v) = source(x, y);
    }
  }
  return out;
}

}  // namespace satstereo
