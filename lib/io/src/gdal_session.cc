#include "gdal_session.h"

#include <cpl_conv.h>
#include <cpl_error.h>

#include <cctype>
#include <mutex>

namespace satstereo::internal {

namespace {
thread_local GdalErrorCapture* current_capture = nullptr;
}  // namespace

void EnsureGdalRegistered() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

GdalErrorCapture::GdalErrorCapture() : previous_(current_capture) {
  current_capture = this;
  CPLPushErrorHandler(&GdalErrorCapture::Handler);
}

GdalErrorCapture::~GdalErrorCapture() {
  CPLPopErrorHandler();
  current_capture = previous_;
}

std::string GdalErrorCapture::Suffix() const { return first_error_.empty() ? "" : "; GDAL: " + first_error_; }

void GdalErrorCapture::ThrowWriteFailure(const std::string& what) const {
  if (out_of_memory_) throw Error(ErrorCategory::kOutOfMemoryBudget, what + " (out of memory)" + Suffix());
  throw Error(ErrorCategory::kIo, what + " (disk full?)" + Suffix());
}

void GdalErrorCapture::Handler(CPLErr level, CPLErrorNum number, const char* message) {
  if (current_capture == nullptr) return;
  if (level != CE_Failure && level != CE_Fatal) return;
  std::string text = message != nullptr ? message : "";
  if (current_capture->first_error_.empty()) current_capture->first_error_ = text;
  // The compressors report their allocation failures as their own errors ("ZSTD_compress(): Allocation
  // error", "Out of memory allocating ...").
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (number == CPLE_OutOfMemory || text.find("out of memory") != std::string::npos ||
      text.find("allocation") != std::string::npos || text.find("cannot allocate") != std::string::npos) {
    current_capture->out_of_memory_ = true;
  }
}

GDALDataType ToGdalType(PixelType type) {
  switch (type) {
    case PixelType::kUInt8: return GDT_Byte;
    case PixelType::kUInt16: return GDT_UInt16;
    case PixelType::kInt16: return GDT_Int16;
    case PixelType::kUInt32: return GDT_UInt32;
    case PixelType::kInt32: return GDT_Int32;
    case PixelType::kFloat32: return GDT_Float32;
    case PixelType::kFloat64: return GDT_Float64;
  }
  return GDT_Unknown;
}

PixelType FromGdalType(GDALDataType type, const std::string& path) {
  switch (type) {
    case GDT_Byte: return PixelType::kUInt8;
    case GDT_UInt16: return PixelType::kUInt16;
    case GDT_Int16: return PixelType::kInt16;
    case GDT_UInt32: return PixelType::kUInt32;
    case GDT_Int32: return PixelType::kInt32;
    case GDT_Float32: return PixelType::kFloat32;
    case GDT_Float64: return PixelType::kFloat64;
    default:
      throw Error(ErrorCategory::kInvalidInput,
                  path + ": pixel type " + GDALGetDataTypeName(type) + " is not supported (complex or 64-bit integer)");
  }
}

ScopedAuxFiles::ScopedAuxFiles(bool enabled) {
  const char* previous = CPLGetThreadLocalConfigOption("GDAL_PAM_ENABLED", nullptr);
  had_previous_ = previous != nullptr;
  if (had_previous_) previous_ = previous;
  CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", enabled ? "YES" : "NO");
}

ScopedAuxFiles::~ScopedAuxFiles() {
  CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", had_previous_ ? previous_.c_str() : nullptr);
}

}  // namespace satstereo::internal
