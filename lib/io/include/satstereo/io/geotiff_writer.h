#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/io/pixel_type.h"

namespace satstereo {

// Where a raster sits on the ground: GDAL geotransform (x0, dx/dcol, dx/drow, y0, dy/dcol, dy/drow;
// (x0, y0) is the outer corner of pixel (0, 0)) and the CRS as WKT (or "EPSG:nnnn").
struct GeoReference {
  std::array<double, 6> geotransform{0, 1, 0, 0, 0, 1};
  std::string crs;  // "" = none
};

struct GeoTiffOptions {
  // Cloud-Optimized GeoTIFF (GDAL's COG driver: tiled, overviews, header first). Otherwise a plain
  // tiled GeoTIFF, for intermediates that are read back whole.
  bool cloud_optimized = true;
  std::string compression = "DEFLATE";
  // The codec's level for DEFLATE, ZSTD and LZMA (1: fastest), 0 for GDAL's default (DEFLATE's is 6).
  // 3: DEFLATE's time on a run's rasters falls by a fifth (a UInt16 count raster's by three fifths)
  // for files at most 1.5 % (count: 15 %) larger (benchmarks/README.md, "Writing a run's outputs").
  int compression_level = 3;
  int block_size = 512;
  // Overview resampling; "" picks NEAREST for integer types (labels, counts) and AVERAGE for floats.
  std::string overview_resampling;
  // NaN for Float32 DSMs; absent = no nodata.
  std::optional<double> nodata;
  // Extra KEY=VALUE metadata items for the default domain.
  std::vector<std::pair<std::string, std::string>> metadata;
  // RPC metadata items (GDAL's RPC domain, see RpcToGdalMetadata) written as the GeoTIFF RPC tag.
  std::map<std::string, std::string> rpc_metadata;
  // A colour table for single-band UInt8 rasters: index -> (r, g, b, a).
  std::vector<std::pair<int, std::array<unsigned char, 4>>> color_table;
  // What each band holds, in band order (GDAL's band description and unit type, which QGIS and
  // gdalinfo show); fewer entries than bands leave the rest undescribed.
  struct Band {
    std::string description, unit;
  };
  std::vector<Band> bands;
  // Category names of band 1, by value: value i is category_names[i], "" for the values without a
  // class. GeoTIFF cannot hold them: they go into GDAL's sidecar, path.aux.xml, written before the
  // raster appears.
  std::vector<std::string> category_names;
  // Returns false and says why when the options cannot work.
  bool Check(std::string* why) const;
};

namespace internal {
struct BandBuffer {
  const void* data;
  std::ptrdiff_t line_bytes;
  int width;
  int height;
};
void WriteGeoTiff(const std::string& path, const std::vector<BandBuffer>& bands, PixelType type,
                  const GeoReference& geo, const GeoTiffOptions& options);
}  // namespace internal

// Writes bands of equal size and type as a GeoTIFF (COG by default, DEFLATE, floating-point predictor
// for floats, 512 x 512 tiles). The file appears under `path` only when complete; on failure nothing
// is left behind and Error(kIo) names the file.
template <typename T>
void WriteGeoTiff(const std::string& path, const std::vector<ImageView<const T>>& bands, const GeoReference& geo,
                  const GeoTiffOptions& options = {}) {
  std::vector<internal::BandBuffer> buffers;
  for (const auto& b : bands) {
    buffers.push_back({b.data, b.stride * static_cast<std::ptrdiff_t>(sizeof(T)), b.width, b.height});
  }
  internal::WriteGeoTiff(path, buffers, PixelTypeOf<T>(), geo, options);
}

template <typename T>
void WriteGeoTiff(const std::string& path, ImageView<const T> band, const GeoReference& geo,
                  const GeoTiffOptions& options = {}) {
  WriteGeoTiff<T>(path, std::vector<ImageView<const T>>{band}, geo, options);
}

// A GeoTIFF written window by window, for rasters that need not sit in memory whole: the windows go
// into an intermediate raster (in memory up to memory_limit_bytes, else a tiled, lightly compressed
// GeoTIFF under a temporary name beside `path`, each window flushed out of GDAL's block cache as it
// is written), which Commit() copies into the COG (or the plain
// tiled GeoTIFF) that WriteGeoTiff would write for the same pixels, to the byte. Cells never written
// read as 0. Without Commit() nothing is left behind. Errors: Error(kIo) naming `path`.
class GeoTiffStream {
 public:
  static constexpr std::size_t kDefaultMemoryLimitBytes = std::size_t{16} << 20;
  GeoTiffStream(const std::string& path, int width, int height, int bands, PixelType type, const GeoReference& geo,
                const GeoTiffOptions& options = {}, std::size_t memory_limit_bytes = kDefaultMemoryLimitBytes);
  ~GeoTiffStream();
  GeoTiffStream(const GeoTiffStream&) = delete;
  GeoTiffStream& operator=(const GeoTiffStream&) = delete;

  // Band `band` (1-based) of the window at (x0, y0); T must be the stream's pixel type.
  template <typename T>
  void Write(int band, int x0, int y0, ImageView<const T> window) {
    WriteRaw(band, x0, y0,
             {window.data, window.stride * static_cast<std::ptrdiff_t>(sizeof(T)), window.width, window.height},
             PixelTypeOf<T>());
  }
  // Band 1's colour table and category names, replacing the options' (before Commit: a labels
  // mosaic names only the codes it holds once they are all written).
  void SetColorTable(const std::vector<std::pair<int, std::array<unsigned char, 4>>>& table);
  void SetCategoryNames(const std::vector<std::string>& names);
  void Commit();

 private:
  void WriteRaw(int band, int x0, int y0, const internal::BandBuffer& window, PixelType type);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace satstereo
