#pragma once

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/core/pixel_window.h"
#include "satstereo/io/pixel_type.h"

namespace satstereo {

// A pixel rectangle [x, x + width) x [y, y + height) of an image, (col, row) order.
// A raster opened read-only through GDAL (any format GDAL reads: NITF, GeoTIFF, PNG, JP2, VRT...).
// The file is never modified. Not thread-safe (GDAL datasets are not): open one per thread.
class RasterDataset {
 public:
  // Throws Error(kIo) naming the file when it is missing, unreadable or not a raster.
  explicit RasterDataset(const std::string& path);
  ~RasterDataset();
  RasterDataset(RasterDataset&&) noexcept;
  RasterDataset& operator=(RasterDataset&&) noexcept;

  const std::string& path() const { return path_; }
  std::string driver_name() const;
  int width() const;
  int height() const;
  int band_count() const;
  // Sample type of a band (1-based, as GDAL).
  PixelType pixel_type(int band = 1) const;
  // Significant bits per sample: NITF ABPP or the TIFF NBITS tag when present (WorldView-3 is
  // 11 bits stored in UInt16), else the size of the type.
  int bit_depth(int band = 1) const;
  std::optional<double> nodata(int band = 1) const;
  // The band's description and unit type ("" when none), and its category names by value.
  std::string band_description(int band = 1) const;
  std::string band_unit(int band = 1) const;
  std::vector<std::string> category_names(int band = 1) const;
  // The affine geotransform when the file has one (GDAL order: x0, dx/dcol, dx/drow, y0, dy/dcol, dy/drow).
  std::optional<std::array<double, 6>> geotransform() const;
  // The CRS as WKT ("" when none).
  std::string crs_wkt() const;
  // The files the dataset reads (GDAL's file list: the file itself, a VRT's sources, sidecars such
  // as _RPC.TXT or .aux.xml).
  std::vector<std::string> files() const;

  // All KEY=VALUE items of a metadata domain ("" = default, "RPC", "IMAGE_STRUCTURE", ...).
  std::map<std::string, std::string> Metadata(const std::string& domain = "") const;
  // The metadata domains present.
  std::vector<std::string> MetadataDomains() const;

  // Reads a window of a band in its native type. Throws Error(kInvalidInput) when T is not the band's
  // type (no silent squeeze of 16-bit data to 8 bits) or the window is outside the raster, and
  // Error(kIo) when GDAL cannot read it (a truncated or corrupt file).
  template <typename T>
  Image<T> Read(int band, const PixelWindow& window) const {
    Image<T> out(window.width, window.height);
    ReadInto(band, window, PixelTypeOf<T>(), out.data(), out.stride() * static_cast<std::ptrdiff_t>(sizeof(T)),
             /*convert=*/false);
    return out;
  }
  template <typename T>
  Image<T> Read(int band = 1) const {
    return Read<T>(band, PixelWindow{0, 0, width(), height()});
  }
  // As Read, but converts to T as GDAL does (rounding and clamping); for previews and masks.
  template <typename T>
  Image<T> ReadAs(int band, const PixelWindow& window) const {
    Image<T> out(window.width, window.height);
    ReadInto(band, window, PixelTypeOf<T>(), out.data(), out.stride() * static_cast<std::ptrdiff_t>(sizeof(T)),
             /*convert=*/true);
    return out;
  }

  // Checks that the end of the pixel data can be read (the last row of every band), which catches
  // truncated files that GDAL opens from their intact header. Throws Error(kIo) naming the file.
  void CheckReadable() const;

 private:
  void ReadInto(int band, const PixelWindow& window, PixelType type, void* data, std::ptrdiff_t line_bytes,
                bool convert) const;
  void* Band(int band) const;

  std::string path_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace satstereo
