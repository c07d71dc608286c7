#include "satstereo/mvs/view_files.h"

#include <filesystem>

#include "satstereo/core/error.h"
#include "satstereo/io/image_metadata.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rpc/rpc_validation.h"

namespace satstereo {

ImageSpec ParseImageSpec(const std::string& text) {
  ImageSpec spec;
  const std::size_t colon = text.rfind(':');
  std::error_code ec;
  if (colon == std::string::npos || std::filesystem::exists(text, ec)) {
    spec.image = text;
  } else {
    spec.image = text.substr(0, colon);
    spec.rpc_file = text.substr(colon + 1);
    if (spec.rpc_file.empty())
      throw Error(ErrorCategory::kInvalidInput, "'" + text + "': the RPC file after ':' is empty");
  }
  if (spec.image.empty()) throw Error(ErrorCategory::kInvalidInput, "'" + text + "': no image");
  return spec;
}

ViewInfo ReadViewInfo(const ImageSpec& spec) {
  const ImageMetadata metadata = ReadImageMetadata(spec.image);
  ViewInfo view;
  view.name = std::filesystem::path(spec.image).filename().string();
  if (spec.rpc_file.empty() && !metadata.has_rpc) {
    throw Error(ErrorCategory::kMissingRpc,
                spec.image + ": the image has no RPC (give one as " + spec.image + ":RPCFILE)");
  }
  view.rpc = ReadRpc(spec.image, spec.rpc_file);
  // The checks of `satstereo rpc check`: a degenerate RPC is named here, not met later as a failed
  // fit or a tile outside the image.
  const RpcValidationReport check = ValidateRpc(view.rpc);
  if (!check.ok()) {
    throw Error(ErrorCategory::kMissingRpc,
                (spec.rpc_file.empty() ? spec.image : spec.rpc_file) + ": the RPC is unusable: " + check.BriefReport());
  }
  view.width = metadata.width;
  view.height = metadata.height;
  if (metadata.acquisition_time) {
    const AcquisitionTime& t = *metadata.acquisition_time;
    view.time_days = DaysSinceEpoch(t.year, t.month, t.day, t.hour, t.minute, t.second);
  }
  if (metadata.sun_azimuth_deg && metadata.sun_elevation_deg) {
    view.sun_azimuth_deg = *metadata.sun_azimuth_deg;
    view.sun_elevation_deg = *metadata.sun_elevation_deg;
  }
  return view;
}

}  // namespace satstereo
