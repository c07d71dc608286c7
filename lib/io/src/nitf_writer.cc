#include "satstereo/io/nitf_writer.h"

#include <cpl_string.h>
#include <gdal.h>

#include <cmath>
#include <cstdio>

#include "gdal_session.h"
#include "satstereo/core/atomic_output.h"
#include "satstereo/core/error.h"
#include "satstereo/io/rpc_io.h"

namespace satstereo {

bool NitfOptions::Check(std::string* why) const {
  if (bits_per_pixel < 1 || bits_per_pixel > 16) return *why = "ABPP must be in [1, 16] for UInt16 pixels", false;
  for (const std::string* field : {&idatim, &file_datetime}) {
    if (field->empty()) continue;
    bool digits = field->size() == 14;
    for (char c : *field) digits = digits && c >= '0' && c <= '9';
    if (!digits) return *why = "date-time '" + *field + "' is not CCYYMMDDhhmmss", false;
  }
  for (const auto& [name, content] : tres) {
    if (name.size() != 6) return *why = "TRE name '" + name + "' is not 6 characters", false;
    if (content.empty() || content.size() > 99999) return *why = "TRE " + name + " has a bad length", false;
  }
  return true;
}

std::string Use00aTre(double angle_to_north_deg, double mean_gsd_m, double obliquity_deg, double sun_elevation_deg,
                      double sun_azimuth_deg) {
  auto bad = [](const char* what, double v) {
    return Error(ErrorCategory::kInvalidInput,
                 std::string("USE00A: ") + what + " " + std::to_string(v) + " out of range");
  };
  const double north = std::fmod(std::fmod(angle_to_north_deg, 360.0) + 360.0, 360.0);
  const double gsd_inches = mean_gsd_m / 0.0254;
  if (!std::isfinite(north)) throw bad("angle to north", angle_to_north_deg);
  if (!(gsd_inches >= 0.0 && gsd_inches < 999.9)) throw bad("mean GSD", mean_gsd_m);
  if (!(obliquity_deg >= 0.0 && obliquity_deg <= 90.0)) throw bad("obliquity", obliquity_deg);
  if (!(sun_elevation_deg >= -90.0 && sun_elevation_deg <= 90.0)) throw bad("sun elevation", sun_elevation_deg);
  if (!(sun_azimuth_deg >= 0.0 && sun_azimuth_deg < 360.0)) throw bad("sun azimuth", sun_azimuth_deg);
  // Field widths of GDAL's nitf_spec.xml (STDI-0002 Appendix D); blanks where a field is not known.
  char text[128];
  std::snprintf(text, sizeof(text),
                "%03d%05.1f%1s%5s%3s%1s%3s%05.2f%6s%12s%15s%4s%1s%3s%1s%1s%02d%5s%3s%6s%6s%6s%+05.1f%05.1f",
                static_cast<int>(std::lround(north)) % 360, gsd_inches, " ", "     ", "   ", " ", "   ", obliquity_deg,
                "      ", "            ", "               ", "    ", " ", "   ", " ", " ", 0, "     ", "   ", "      ",
                "      ", "      ", sun_elevation_deg, sun_azimuth_deg);
  std::string tre(text);
  if (tre.size() != 107) {
    throw Error(ErrorCategory::kInvalidInput,
                "USE00A: formatted to " + std::to_string(tre.size()) + " characters, not 107");
  }
  return tre;
}

void WriteNitf(const std::string& path, ImageView<const std::uint16_t> image, const NitfOptions& options) {
  using namespace internal;
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, path + ": " + why);
  if (image.width <= 0 || image.height <= 0) throw Error(ErrorCategory::kInvalidInput, path + ": empty image");
  if (image.width > 99999 || image.height > 99999) {
    throw Error(ErrorCategory::kInvalidInput, path + ": larger than a NITF image segment allows (99999 px)");
  }
  EnsureGdalRegistered();
  ScopedNoAuxFiles no_aux;
  GdalErrorCapture errors;
  AtomicOutput output(path);
  GdalDatasetPtr mem(GDALCreate(GDALGetDriverByName("MEM"), "", image.width, image.height, 0, GDT_UInt16, nullptr));
  if (!mem) throw Error(ErrorCategory::kIo, path + ": cannot create an in-memory raster" + errors.Suffix());
  char pointer[64] = {};  // CPLPrintPointer does not terminate the string
  CPLPrintPointer(pointer, const_cast<std::uint16_t*>(image.data), sizeof(pointer));
  CPLStringList add;
  add.SetNameValue("DATAPOINTER", pointer);
  add.SetNameValue("PIXELOFFSET", "2");
  add.SetNameValue("LINEOFFSET", std::to_string(image.stride * 2).c_str());
  if (GDALAddBand(mem.get(), GDT_UInt16, add.List()) != CE_None) {
    throw Error(ErrorCategory::kIo, path + ": cannot wrap the image" + errors.Suffix());
  }
  if (options.has_rpc) {
    CPLStringList rpc;
    for (const auto& [key, value] : RpcToGdalMetadata(RoundedForRpc00b(options.rpc))) {
      rpc.SetNameValue(key.c_str(), value.c_str());
    }
    GDALSetMetadata(mem.get(), rpc.List(), "RPC");
  }
  CPLStringList create;
  create.SetNameValue("ABPP", std::to_string(options.bits_per_pixel).c_str());
  create.SetNameValue("IC", "NC");
  if (!options.idatim.empty()) create.SetNameValue("IDATIM", options.idatim.c_str());
  if (!options.file_datetime.empty()) create.SetNameValue("FDT", options.file_datetime.c_str());
  create.SetNameValue("RPC00B", options.has_rpc ? "YES" : "NO");
  for (const auto& [name, content] : options.tres) create.AddString(("TRE=" + name + "=" + content).c_str());
  {
    GdalDatasetPtr written(GDALCreateCopy(GDALGetDriverByName("NITF"), output.temp_path().c_str(), mem.get(), FALSE,
                                          create.List(), nullptr, nullptr));
    if (!written) throw Error(ErrorCategory::kIo, path + ": cannot write NITF" + errors.Suffix());
    GDALClose(written.release());
    if (!errors.first_error().empty()) errors.ThrowWriteFailure(path + ": writing failed");
  }
  output.Commit();
}

}  // namespace satstereo
