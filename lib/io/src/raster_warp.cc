#include "satstereo/io/raster_warp.h"

#include <cpl_string.h>
#include <gdal.h>
#include <gdalwarper.h>
#include <ogr_srs_api.h>

#include <limits>

#include "gdal_session.h"
#include "satstereo/core/error.h"

namespace satstereo {

namespace {
std::string ToWkt(const std::string& crs, const std::string& what) {
  OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
  if (OSRSetFromUserInput(srs, crs.c_str()) != OGRERR_NONE) {
    OSRDestroySpatialReference(srs);
    throw Error(ErrorCategory::kInvalidInput, what + ": CRS '" + crs.substr(0, 60) + "' is not valid");
  }
  char* wkt = nullptr;
  OSRExportToWkt(srs, &wkt);
  std::string out = wkt != nullptr ? wkt : "";
  CPLFree(wkt);
  OSRDestroySpatialReference(srs);
  return out;
}
}  // namespace

bool IsGeographicCrs(const std::string& crs) {
  OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
  if (OSRSetFromUserInput(srs, crs.c_str()) != OGRERR_NONE) {
    OSRDestroySpatialReference(srs);
    throw Error(ErrorCategory::kInvalidInput, "CRS '" + crs.substr(0, 60) + "' is not valid");
  }
  const bool geographic = OSRIsGeographic(srs) != 0;
  OSRDestroySpatialReference(srs);
  return geographic;
}

Image<float> WarpOntoGrid(const std::string& path, const TargetGrid& grid, const std::string& resampling) {
  using namespace internal;
  if (grid.width <= 0 || grid.height <= 0 || static_cast<double>(grid.width) * grid.height > 1e9) {
    throw Error(ErrorCategory::kInvalidInput, path + ": bad target grid for reprojection");
  }
  EnsureGdalRegistered();
  GdalErrorCapture errors;
  GdalDatasetPtr source(GDALOpen(path.c_str(), GA_ReadOnly));
  if (!source) throw Error(ErrorCategory::kIo, path + ": cannot open" + errors.Suffix());
  const char* source_wkt = GDALGetProjectionRef(source.get());
  double gt[6];
  if (source_wkt == nullptr || source_wkt[0] == '\0' || GDALGetGeoTransform(source.get(), gt) != CE_None) {
    throw Error(ErrorCategory::kInvalidInput, path + ": no georeference (CRS and geotransform) to reproject from");
  }
  const std::string target_wkt = ToWkt(grid.crs, path);
  Image<float> out(grid.width, grid.height, std::numeric_limits<float>::quiet_NaN());
  GdalDatasetPtr target(GDALCreate(GDALGetDriverByName("MEM"), "", grid.width, grid.height, 0, GDT_Float32, nullptr));
  char pointer[64] = {};
  CPLPrintPointer(pointer, out.data(), sizeof(pointer));
  CPLStringList add;
  add.SetNameValue("DATAPOINTER", pointer);
  add.SetNameValue("PIXELOFFSET", "4");
  add.SetNameValue("LINEOFFSET", std::to_string(out.stride() * 4).c_str());
  GDALAddBand(target.get(), GDT_Float32, add.List());
  GDALSetGeoTransform(target.get(), const_cast<double*>(grid.geotransform.data()));
  GDALSetProjection(target.get(), target_wkt.c_str());
  GDALSetRasterNoDataValue(GDALGetRasterBand(target.get(), 1), std::numeric_limits<double>::quiet_NaN());
  GDALResampleAlg alg = GRA_Bilinear;
  if (resampling == "near")
    alg = GRA_NearestNeighbour;
  else if (resampling == "cubic")
    alg = GRA_Cubic;
  else if (resampling != "bilinear")
    throw Error(ErrorCategory::kInvalidInput, "unknown resampling " + resampling);
  GDALWarpOptions* options = GDALCreateWarpOptions();
  options->nBandCount = 1;
  options->panSrcBands = static_cast<int*>(CPLMalloc(sizeof(int)));
  options->panDstBands = static_cast<int*>(CPLMalloc(sizeof(int)));
  options->panSrcBands[0] = options->panDstBands[0] = 1;
  int has_nodata = 0;
  const double nodata = GDALGetRasterNoDataValue(GDALGetRasterBand(source.get(), 1), &has_nodata);
  if (has_nodata) {
    options->padfSrcNoDataReal = static_cast<double*>(CPLMalloc(sizeof(double)));
    options->padfSrcNoDataReal[0] = nodata;
  }
  options->padfDstNoDataReal = static_cast<double*>(CPLMalloc(sizeof(double)));
  options->padfDstNoDataReal[0] = std::numeric_limits<double>::quiet_NaN();
  options->papszWarpOptions = CSLSetNameValue(options->papszWarpOptions, "INIT_DEST", "NO_DATA");
  const CPLErr status = GDALReprojectImage(source.get(), source_wkt, target.get(), target_wkt.c_str(), alg, 0.0, 0.125,
                                           nullptr, nullptr, options);
  GDALDestroyWarpOptions(options);
  if (status != CE_None) throw Error(ErrorCategory::kIo, path + ": reprojection failed" + errors.Suffix());
  return out;
}

}  // namespace satstereo
