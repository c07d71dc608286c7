#include "satstereo/io/geotiff_writer.h"

#include <cpl_string.h>
#include <gdal.h>
#include <ogr_srs_api.h>

#include "gdal_session.h"
#include "satstereo/core/atomic_output.h"
#include "satstereo/core/error.h"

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
  return true;
}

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
  GDALSetGeoTransform(mem.get(), const_cast<double*>(geo.geotransform.data()));
  if (!geo.crs.empty()) {
    OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
    OSRSetAxisMappingStrategy(srs, OAMS_TRADITIONAL_GIS_ORDER);
    if (OSRSetFromUserInput(srs, geo.crs.c_str()) != OGRERR_NONE) {
      OSRDestroySpatialReference(srs);
      throw Error(ErrorCategory::kInvalidInput, path + ": CRS '" + geo.crs.substr(0, 60) + "' is not valid");
    }
    GDALSetSpatialRef(mem.get(), srs);
    OSRDestroySpatialReference(srs);
  }
  for (int b = 1; b <= static_cast<int>(bands.size()); ++b) {
    GDALRasterBandH h = GDALGetRasterBand(mem.get(), b);
    if (options.nodata) GDALSetRasterNoDataValue(h, *options.nodata);
  }
  if (!options.color_table.empty()) {
    GDALColorTableH table = GDALCreateColorTable(GPI_RGB);
    for (const auto& [index, rgba] : options.color_table) {
      const GDALColorEntry entry{rgba[0], rgba[1], rgba[2], rgba[3]};
      GDALSetColorEntry(table, index, &entry);
    }
    GDALSetRasterColorTable(GDALGetRasterBand(mem.get(), 1), table);
    GDALDestroyColorTable(table);
  }
  for (const auto& [key, value] : options.metadata) {
    GDALSetMetadataItem(mem.get(), key.c_str(), value.c_str(), nullptr);
  }

  if (!options.rpc_metadata.empty()) {
    CPLStringList rpc;
    for (const auto& [key, value] : options.rpc_metadata) rpc.SetNameValue(key.c_str(), value.c_str());
    GDALSetMetadata(mem.get(), rpc.List(), "RPC");
  }
  const bool is_float = IsFloatingPoint(type);
  CPLStringList create;
  create.SetNameValue("COMPRESS", options.compression.c_str());
  create.SetNameValue("BLOCKSIZE", std::to_string(options.block_size).c_str());
  create.SetNameValue("BIGTIFF", "IF_SAFER");
  create.SetNameValue("NUM_THREADS", "1");  // the caller owns the threads
  if (options.compression != "NONE") create.SetNameValue("PREDICTOR", is_float ? "FLOATING_POINT" : "STANDARD");
  GDALDriverH driver;
  if (options.cloud_optimized) {
    driver = GDALGetDriverByName("COG");
    const std::string resampling =
        !options.overview_resampling.empty() ? options.overview_resampling : (is_float ? "AVERAGE" : "NEAREST");
    create.SetNameValue("RESAMPLING", resampling.c_str());
    create.SetNameValue("OVERVIEWS", "AUTO");
  } else {
    driver = GDALGetDriverByName("GTiff");
    create.SetNameValue("TILED", "YES");
    create.SetNameValue("BLOCKXSIZE", std::to_string(options.block_size).c_str());
    create.SetNameValue("BLOCKYSIZE", std::to_string(options.block_size).c_str());
    create.SetNameValue("BLOCKSIZE", nullptr);
    if (options.compression != "NONE") create.SetNameValue("PREDICTOR", is_float ? "3" : "2");
  }
  if (driver == nullptr) throw Error(ErrorCategory::kIo, path + ": GDAL has no COG/GTiff driver");
  {
    GdalDatasetPtr written(
        GDALCreateCopy(driver, output.temp_path().c_str(), mem.get(), FALSE, create.List(), nullptr, nullptr));
    if (!written) throw Error(ErrorCategory::kIo, path + ": cannot write GeoTIFF" + errors.Suffix());
    // Closing flushes the last tiles: a full disk shows up here, not at CreateCopy.
    GDALClose(written.release());
    if (!errors.first_error().empty()) {
      throw Error(ErrorCategory::kIo, path + ": writing failed (disk full?)" + errors.Suffix());
    }
  }
  output.Commit();
}

}  // namespace internal
}  // namespace satstereo
