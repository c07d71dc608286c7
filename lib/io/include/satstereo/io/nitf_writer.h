#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// What a single-image NITF 2.1 file carries besides its pixels (GDAL's NITF driver writes it).
struct NitfOptions {
  int bits_per_pixel = 11;  // ABPP: significant bits of the UInt16 samples (WorldView-3 pan: 11)
  std::string idatim;       // image date-time "CCYYMMDDhhmmss" (UTC); "" = none
  // FDT, the file's date-time "CCYYMMDDhhmmss"; "" = now (GDAL's default), which makes the bytes
  // depend on when the file was written.
  std::string file_datetime;
  bool has_rpc = false;  // write the RPC00B TRE from `rpc` (see RoundedForRpc00b: it is rounded)
  RpcModel rpc;
  // Raw image-segment TREs, name and content (e.g. "USE00A" and its 107 characters; see Use00aTre).
  std::vector<std::pair<std::string, std::string>> tres;
  bool Check(std::string* why) const;
};

// Writes a one-band UInt16 NITF. The file appears under `path` only when complete; Error(kIo) names
// the file on failure, Error(kInvalidInput) for bad options.
void WriteNitf(const std::string& path, ImageView<const std::uint16_t> image, const NitfOptions& options);

// The USE00A TRE (STDI-0002 Appendix D, 107 characters) with the angles satstereo reads back
// (ImageMetadata): angle to north, mean GSD (inches, as the TRE defines it), obliquity (off-nadir
// angle of the line of sight), sun elevation and azimuth, all in degrees. Out-of-range values throw
// Error(kInvalidInput).
std::string Use00aTre(double angle_to_north_deg, double mean_gsd_m, double obliquity_deg, double sun_elevation_deg,
                      double sun_azimuth_deg);

}  // namespace satstereo
