#include "satstereo/io/geotiff_writer.h"

#include <cpl_conv.h>
#include <cpl_string.h>
#include <gdal.h>
#include <ogr_srs_api.h>

#include <atomic>
#include <filesystem>

#include "gdal_session.h"
#include "satstereo/core/atomic_output.h"
#include "satstereo/core/error.h"
#include "satstereo/core/free_memory.h"

namespace satstereo {

bool GeoTiffOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (block_size < 16 || block_size > 4096 || block_size % 16 != 0) {
    return fail("block_size " + std::to_string(block_size) + " must be a multiple of 16 in [16, 4096]");
  }
  static const char* const kCompressions[] = {"NONE", "DEFLATE", "LZW", "ZSTD", "LZMA"};
  bool known = false;
  for (const char* c : kCompressions) known = known || compression == c;
  if (!known) return fail("compression '" + compression + "' is not one of NONE, DEFLATE, LZW, ZSTD, LZMA");
  const int max_level = compression == "ZSTD" ? 22 : 9;
  if (compression_level < 0 || compression_level > max_level) {
    return fail("compression_level " + std::to_string(compression_level) + " must be in [0, " +
                std::to_string(max_level) + "] for " + compression);
  }
  return true;
}

namespace {

using internal::EnsureGdalRegistered;
using internal::GdalDatasetPtr;
using internal::GdalErrorCapture;
using internal::ScopedNoAuxFiles;
using internal::ToGdalType;

// Georeference, nodata, colour table and metadata of a dataset about to be written as `path`.
void Describe(GDALDatasetH ds, int band_count, const std::string& path, const GeoReference& geo,
              const GeoTiffOptions& options) {
  GDALSetGeoTransform(ds, const_cast<double*>(geo.geotransform.data()));
  if (!geo.crs.empty()) {
    OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
    OSRSetAxisMappingStrategy(srs, OAMS_TRADITIONAL_GIS_ORDER);
    if (OSRSetFromUserInput(srs, geo.crs.c_str()) != OGRERR_NONE) {
      OSRDestroySpatialReference(srs);
      throw Error(ErrorCategory::kInvalidInput, path + ": CRS '" + geo.crs.substr(0, 60) + "' is not valid");
    }
    GDALSetSpatialRef(ds, srs);
    OSRDestroySpatialReference(srs);
  }
  for (int b = 1; b <= band_count; ++b) {
    GDALRasterBandH h = GDALGetRasterBand(ds, b);
    if (options.nodata) GDALSetRasterNoDataValue(h, *options.nodata);
    if (b <= static_cast<int>(options.bands.size())) {
      const GeoTiffOptions::Band& band = options.bands[static_cast<std::size_t>(b - 1)];
      if (!band.description.empty()) GDALSetDescription(h, band.description.c_str());
      if (!band.unit.empty()) GDALSetRasterUnitType(h, band.unit.c_str());
    }
  }

  if (!options.color_table.empty()) {
    GDALColorTableH table = GDALCreateColorTable(GPI_RGB);
    for (const auto& [index, rgba] : options.color_table) {
      const GDALColorEntry entry{rgba[0], rgba[1], rgba[2], rgba[3]};
      GDALSetColorEntry(table, index, &entry);
    }
    GDALSetRasterColorTable(GDALGetRasterBand(ds, 1), table);
    GDALDestroyColorTable(table);
  }
  for (const auto& [key, value] : options.metadata) {
    GDALSetMetadataItem(ds, key.c_str(), value.c_str(), nullptr);
  }

  if (!options.rpc_metadata.empty()) {
    CPLStringList rpc;
    for (const auto& [key, value] : options.rpc_metadata) rpc.SetNameValue(key.c_str(), value.c_str());
    GDALSetMetadata(ds, rpc.List(), "RPC");
  }
}

CPLStringList CreateOptions(const GeoTiffOptions& options, PixelType type) {
  const bool is_float = IsFloatingPoint(type);
  CPLStringList create;
  create.SetNameValue("COMPRESS", options.compression.c_str());
  create.SetNameValue("BLOCKSIZE", std::to_string(options.block_size).c_str());
  create.SetNameValue("BIGTIFF", "IF_SAFER");
  create.SetNameValue("NUM_THREADS", "1");  // the caller owns the threads
  if (options.compression != "NONE") create.SetNameValue("PREDICTOR", is_float ? "FLOATING_POINT" : "STANDARD");
  const bool has_level =
      options.compression == "DEFLATE" || options.compression == "ZSTD" || options.compression == "LZMA";
  const std::string level = std::to_string(options.compression_level);
  if (has_level && options.compression_level > 0) {
    if (options.cloud_optimized) {
      create.SetNameValue("LEVEL", level.c_str());
    } else {
      const char* key = options.compression == "DEFLATE" ? "ZLEVEL"
                        : options.compression == "ZSTD"  ? "ZSTD_LEVEL"
                                                         : "LZMA_PRESET";
      create.SetNameValue(key, level.c_str());
    }
  }
  if (options.cloud_optimized) {
    const std::string resampling =
        !options.overview_resampling.empty() ? options.overview_resampling : (is_float ? "AVERAGE" : "NEAREST");
    create.SetNameValue("RESAMPLING", resampling.c_str());
    create.SetNameValue("OVERVIEWS", "AUTO");
  } else {
    create.SetNameValue("TILED", "YES");
    create.SetNameValue("BLOCKXSIZE", std::to_string(options.block_size).c_str());
    create.SetNameValue("BLOCKYSIZE", std::to_string(options.block_size).c_str());
    create.SetNameValue("BLOCKSIZE", nullptr);
    if (options.compression != "NONE") create.SetNameValue("PREDICTOR", is_float ? "3" : "2");
  }
  return create;
}

// CreateCopy of `source` to `temp` as a COG or a tiled GeoTIFF; Error(kIo) naming `path`.
void CopyInto(GDALDatasetH source, const std::string& temp, const std::string& path, const GeoTiffOptions& options,
              const CPLStringList& create, const GdalErrorCapture& errors) {
  GDALDriverH driver = GDALGetDriverByName(options.cloud_optimized ? "COG" : "GTiff");
  if (driver == nullptr) throw Error(ErrorCategory::kIo, path + ": GDAL has no COG/GTiff driver");
  // The COG driver builds the overviews in a temporary ZSTD file at ZSTD's level 9 unless told otherwise:
  // level 1 leaves the output's bytes as they are and saves a tenth of a small raster's copy.
  const bool temporary_level = options.cloud_optimized && options.compression != "ZSTD" &&
                               CPLGetConfigOption("ZSTD_LEVEL_OVERVIEW", nullptr) == nullptr;
  if (temporary_level) CPLSetThreadLocalConfigOption("ZSTD_LEVEL_OVERVIEW", "1");
  GdalDatasetPtr written(GDALCreateCopy(driver, temp.c_str(), source, FALSE, create.List(), nullptr, nullptr));
  if (temporary_level) CPLSetThreadLocalConfigOption("ZSTD_LEVEL_OVERVIEW", nullptr);
  if (!written) errors.ThrowWriteFailure(path + ": cannot write GeoTIFF");
  // Closing flushes the last tiles: a full disk shows up here, not at CreateCopy.
  GDALClose(written.release());
  if (!errors.first_error().empty()) errors.ThrowWriteFailure(path + ": writing failed");
}

// GeoTIFF has no place for category names: GDAL keeps them in its PAM sidecar, `path`.aux.xml, which
// GDAL and QGIS read with the file. The sidecar is made from the written `temp` (PAM on for this one
// open) and appears under its name before the raster does.
void WriteCategoryNames(const std::string& temp, const std::string& path, const std::vector<std::string>& names) {
  AtomicOutput sidecar(path + ".aux.xml");
  {
    const internal::ScopedAuxFiles pam(true);  // for this one open
    GdalErrorCapture errors;
    GdalDatasetPtr ds(GDALOpen(temp.c_str(), GA_ReadOnly));
    if (!ds) errors.ThrowWriteFailure(path + ": cannot reopen for its category names");
    CPLStringList list;
    for (const std::string& name : names) list.AddString(name.c_str());
    GDALSetRasterCategoryNames(GDALGetRasterBand(ds.get(), 1), list.List());
    GDALClose(ds.release());  // writes temp.aux.xml
  }
  std::error_code ec;
  std::filesystem::rename(temp + ".aux.xml", sidecar.temp_path(), ec);
  if (ec) throw Error(ErrorCategory::kIo, path + ".aux.xml: cannot write the category names: " + ec.message());
  sidecar.Commit();
}

}  // namespace

namespace internal {

void WriteGeoTiff(const std::string& path, const std::vector<BandBuffer>& bands, PixelType type,
                  const GeoReference& geo, const GeoTiffOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, path + ": " + why);
  const int width = bands.empty() ? 0 : bands.front().width;
  const int height = bands.empty() ? 0 : bands.front().height;
  for (const BandBuffer& band : bands) {
    if (band.width != width || band.height != height) {
      throw Error(ErrorCategory::kInvalidInput, path + ": bands of different sizes cannot share a GeoTIFF");
    }
  }
  if (bands.empty() || width == 0 || height == 0) {
    throw Error(ErrorCategory::kInvalidInput, path + ": nothing to write (empty raster)");
  }
  if (!options.color_table.empty() && (bands.size() != 1 || type != PixelType::kUInt8)) {
    throw Error(ErrorCategory::kInvalidInput, path + ": a colour table needs a single UInt8 band");
  }
  EnsureGdalRegistered();
  ScopedNoAuxFiles no_aux;
  GdalErrorCapture errors;
  AtomicOutput output(path);

  // The pixels are wrapped in a MEM dataset (no copy) and CreateCopy'd: the COG driver only writes
  // by copy, since it must lay out overviews and tiles before it writes the header.
  GDALDriverH mem_driver = GDALGetDriverByName("MEM");
  GdalDatasetPtr mem(GDALCreate(mem_driver, "", width, height, 0, ToGdalType(type), nullptr));
  if (!mem) throw Error(ErrorCategory::kIo, path + ": cannot create an in-memory raster" + errors.Suffix());
  for (const BandBuffer& band : bands) {
    char pointer[64] = {};  // CPLPrintPointer does not terminate the string
    CPLPrintPointer(pointer, const_cast<void*>(band.data), sizeof(pointer));
    CPLStringList add;
    add.SetNameValue("DATAPOINTER", pointer);
    add.SetNameValue("PIXELOFFSET", std::to_string(PixelTypeSize(type)).c_str());
    add.SetNameValue("LINEOFFSET", std::to_string(band.line_bytes).c_str());
    if (GDALAddBand(mem.get(), ToGdalType(type), add.List()) != CE_None) {
      throw Error(ErrorCategory::kIo, path + ": cannot wrap a band" + errors.Suffix());
    }
  }
  Describe(mem.get(), static_cast<int>(bands.size()), path, geo, options);
  CPLStringList create = CreateOptions(options, type);
  CopyInto(mem.get(), output.temp_path(), path, options, create, errors);
  if (!options.category_names.empty()) WriteCategoryNames(output.temp_path(), path, options.category_names);
  output.Commit();
}

}  // namespace internal
using internal::EnsureGdalRegistered;
using internal::GdalDatasetPtr;
using internal::GdalErrorCapture;
using internal::ScopedNoAuxFiles;
using internal::ToGdalType;

struct GeoTiffStream::Impl {
  std::string path;
  int width = 0, height = 0, bands = 0;
  PixelType type;
  GeoTiffOptions options;
  std::unique_ptr<AtomicOutput> output, intermediate;  // intermediate: on disk only
  GdalDatasetPtr dataset;
};

GeoTiffStream::GeoTiffStream(const std::string& path, int width, int height, int bands, PixelType type,
                             const GeoReference& geo, const GeoTiffOptions& options, std::size_t memory_limit_bytes)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, path + ": " + why);
  if (width <= 0 || height <= 0 || bands <= 0) {
    throw Error(ErrorCategory::kInvalidInput, path + ": nothing to write (empty raster)");
  }
  if (!options.color_table.empty() && (bands != 1 || type != PixelType::kUInt8)) {
    throw Error(ErrorCategory::kInvalidInput, path + ": a colour table needs a single UInt8 band");
  }
  EnsureGdalRegistered();
  ScopedNoAuxFiles no_aux;
  GdalErrorCapture errors;
  Impl& m = *impl_;
  m.path = path;
  m.width = width;
  m.height = height;
  m.bands = bands;
  m.type = type;
  m.options = options;
  m.output = std::make_unique<AtomicOutput>(path);
  // Up to memory_limit_bytes the intermediate is a MEM dataset (what WriteGeoTiff copies from: twice
  // as fast a copy, at a bounded cost); beyond, a lightly compressed tiled GeoTIFF on disk beside the output.
  const bool in_memory = 1.0 * width * height * bands * static_cast<double>(PixelTypeSize(type)) <=
                         static_cast<double>(memory_limit_bytes);
  if (in_memory) {
    m.dataset.reset(GDALCreate(GDALGetDriverByName("MEM"), "", width, height, bands, ToGdalType(type), nullptr));
  } else {
    CPLStringList create;
    create.SetNameValue("TILED", "YES");
    create.SetNameValue("BLOCKXSIZE", std::to_string(options.block_size).c_str());
    create.SetNameValue("BLOCKYSIZE", std::to_string(options.block_size).c_str());
    create.SetNameValue("BIGTIFF", "IF_SAFER");
    create.SetNameValue("SPARSE_OK", "TRUE");
    create.SetNameValue("COMPRESS", "DEFLATE");
    create.SetNameValue("ZLEVEL", "1");
    m.intermediate = std::make_unique<AtomicOutput>(path + ".stream.tif");
    m.dataset.reset(GDALCreate(GDALGetDriverByName("GTiff"), m.intermediate->temp_path().c_str(), width, height, bands,
                               ToGdalType(type), create.List()));
  }
  if (!m.dataset) throw Error(ErrorCategory::kIo, path + ": cannot create the intermediate GeoTIFF" + errors.Suffix());
  Describe(m.dataset.get(), bands, path, geo, options);
}

GeoTiffStream::~GeoTiffStream() = default;

void GeoTiffStream::WriteRaw(int band, int x0, int y0, const internal::BandBuffer& w, PixelType type) {
  Impl& m = *impl_;
  if (!m.dataset) throw Error(ErrorCategory::kInvalidInput, m.path + ": written after Commit()");
  if (type != m.type || band < 1 || band > m.bands || x0 < 0 || y0 < 0 || w.width <= 0 || w.height <= 0 ||
      x0 + w.width > m.width || y0 + w.height > m.height) {
    throw Error(ErrorCategory::kInvalidInput, m.path + ": a window outside the raster, or of another type");
  }
  GdalErrorCapture errors;
  const int size = PixelTypeSize(type);
  if (GDALRasterIO(GDALGetRasterBand(m.dataset.get(), band), GF_Write, x0, y0, w.width, w.height,
                   const_cast<void*>(w.data), w.width, w.height, ToGdalType(type), size, w.line_bytes) != CE_None) {
    errors.ThrowWriteFailure(m.path + ": writing a window failed");
  }
  // On disk, the window's blocks leave the cache now: memory stays that of a window, not the raster's.
  if (m.intermediate) GDALFlushRasterCache(GDALGetRasterBand(m.dataset.get(), band));
}

void GeoTiffStream::SetColorTable(const std::vector<std::pair<int, std::array<unsigned char, 4>>>& table) {
  Impl& m = *impl_;
  m.options.color_table = table;
  GDALColorTableH colors = GDALCreateColorTable(GPI_RGB);
  for (const auto& [index, rgba] : table) {
    const GDALColorEntry entry{rgba[0], rgba[1], rgba[2], rgba[3]};
    GDALSetColorEntry(colors, index, &entry);
  }
  GDALRasterBandH band = GDALGetRasterBand(m.dataset.get(), 1);
  {
    // A GeoTIFF intermediate whose windows are written cannot change its photometric tag, and
    // libtiff says so ("Cannot modify tag PhotometricInterpretation while writing"); GDAL keeps the
    // palette on the open band all the same, and the copy in Commit reads it from there.
    GdalErrorCapture quiet;
    GDALSetRasterColorTable(band, colors);
  }
  GDALDestroyColorTable(colors);
  if (GDALGetRasterColorTable(band) == nullptr) {
    throw Error(ErrorCategory::kIo, m.path + ": the intermediate refused the colour table");
  }
}

void GeoTiffStream::SetCategoryNames(const std::vector<std::string>& names) { impl_->options.category_names = names; }

void GeoTiffStream::Commit() {
  Impl& m = *impl_;
  ScopedNoAuxFiles no_aux;
  GdalErrorCapture errors;
  GDALFlushCache(m.dataset.get());
  if (!errors.first_error().empty()) errors.ThrowWriteFailure(m.path + ": writing failed");
  // The copy's buffers (GDAL's overview chunks and blocks) then take the pages the windows freed.
  ReleaseFreeMemory();
  CopyInto(m.dataset.get(), m.output->temp_path(), m.path, m.options, CreateOptions(m.options, m.type), errors);
  GDALClose(m.dataset.release());
  if (!m.options.category_names.empty()) WriteCategoryNames(m.output->temp_path(), m.path, m.options.category_names);
  m.output->Commit();
  m.intermediate.reset();  // removes the intermediate
}

}  // namespace satstereo
