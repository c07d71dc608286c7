#pragma once

#include <gdal.h>

#include <memory>
#include <string>

#include "satstereo/core/error.h"
#include "satstereo/core/non_copyable.h"
#include "satstereo/io/pixel_type.h"

namespace satstereo::internal {

// Registers GDAL's drivers once per process (thread-safe).
void EnsureGdalRegistered();

// Collects the GDAL errors raised on this thread while it lives (GDAL error handlers are per
// thread), so that a failure can name GDAL's own reason; warnings are kept too. It also keeps GDAL
// from printing to stderr: the library never owns the terminal.
class GdalErrorCapture : NonCopyable {
 public:
  GdalErrorCapture();
  ~GdalErrorCapture();

  // The first error message (or "" when none).
  const std::string& first_error() const { return first_error_; }
  // "; GDAL: <first error>" or "" — ready to append to a message.
  std::string Suffix() const;
  // An error said memory ran out (CPLE_OutOfMemory, or a codec's allocation failure in its text).
  bool out_of_memory() const { return out_of_memory_; }
  // A write that failed: out of memory (exit 9) or else the disk (exit 8), with GDAL's message.
  [[noreturn]] void ThrowWriteFailure(const std::string& what) const;

 private:
  static void Handler(CPLErr level, CPLErrorNum number, const char* message);
  std::string first_error_;
  bool out_of_memory_ = false;
  GdalErrorCapture* previous_;
};

struct GdalDatasetCloser {
  void operator()(GDALDatasetH h) const {
    if (h != nullptr) GDALClose(h);
  }
};
using GdalDatasetPtr = std::unique_ptr<std::remove_pointer_t<GDALDatasetH>, GdalDatasetCloser>;

GDALDataType ToGdalType(PixelType type);
// Throws Error(kInvalidInput) naming `path` for a GDAL type satstereo does not handle.
PixelType FromGdalType(GDALDataType type, const std::string& path);

// For the lifetime of the object, this thread writes GDAL's .aux.xml side files (PAM) or not; the
// setting before is restored after.
class ScopedAuxFiles {
 public:
  explicit ScopedAuxFiles(bool enabled);
  ~ScopedAuxFiles();

 private:
  std::string previous_;
  bool had_previous_;
};

// No .aux.xml side files: an output must be one file that appears complete, never a file plus a
// stray sidecar.
class ScopedNoAuxFiles : public ScopedAuxFiles {
 public:
  ScopedNoAuxFiles() : ScopedAuxFiles(false) {}
};

}  // namespace satstereo::internal
