#include "satstereo/io/png_writer.h"

#include <cpl_string.h>
#include <gdal.h>

#include "gdal_session.h"
#include "satstereo/core/atomic_output.h"
#include "satstereo/core/error.h"

namespace satstereo {

using internal::GdalDatasetPtr;

void WritePng(const std::string& path, const std::vector<ImageView<const unsigned char>>& bands, int level) {
  if (level < 1 || level > 9) {
    throw Error(ErrorCategory::kInvalidInput, path + ": PNG level " + std::to_string(level) + " is not in [1, 9]");
  }
  if (bands.empty() || bands.size() == 2 || bands.size() > 4) {
    throw Error(ErrorCategory::kInvalidInput,
                path + ": a PNG has 1, 3 or 4 bands, not " + std::to_string(bands.size()));
  }
  const int width = bands.front().width;
  const int height = bands.front().height;
  for (const auto& b : bands) {
    if (b.width != width || b.height != height || b.empty()) {
      throw Error(ErrorCategory::kInvalidInput, path + ": PNG bands must be non-empty and of equal size");
    }
  }
  internal::EnsureGdalRegistered();
  internal::ScopedNoAuxFiles no_aux;
  internal::GdalErrorCapture errors;
  AtomicOutput output(path);
  GdalDatasetPtr mem(GDALCreate(GDALGetDriverByName("MEM"), "", width, height, 0, GDT_Byte, nullptr));
  if (!mem) throw Error(ErrorCategory::kIo, path + ": cannot create an in-memory raster" + errors.Suffix());
  for (const auto& band : bands) {
    char pointer[64] = {};  // CPLPrintPointer does not terminate the string
    CPLPrintPointer(pointer, const_cast<unsigned char*>(band.data), sizeof(pointer));
    CPLStringList add;
    add.SetNameValue("DATAPOINTER", pointer);
    add.SetNameValue("PIXELOFFSET", "1");
    add.SetNameValue("LINEOFFSET", std::to_string(band.stride).c_str());
    GDALAddBand(mem.get(), GDT_Byte, add.List());
  }
  static const GDALColorInterp kRgba[] = {GCI_RedBand, GCI_GreenBand, GCI_BlueBand, GCI_AlphaBand};
  if (bands.size() >= 3) {
    for (int b = 0; b < static_cast<int>(bands.size()); ++b) {
      GDALSetRasterColorInterpretation(GDALGetRasterBand(mem.get(), b + 1), kRgba[b]);
    }
  }
  {
    CPLStringList create;
    create.SetNameValue("ZLEVEL", std::to_string(level).c_str());
    GdalDatasetPtr png(GDALCreateCopy(GDALGetDriverByName("PNG"), output.temp_path().c_str(), mem.get(), FALSE,
                                      create.List(), nullptr, nullptr));
    if (!png) throw Error(ErrorCategory::kIo, path + ": cannot write PNG" + errors.Suffix());
    GDALClose(png.release());
    if (!errors.first_error().empty()) throw Error(ErrorCategory::kIo, path + ": writing failed" + errors.Suffix());
  }
  output.Commit();
}

}  // namespace satstereo
