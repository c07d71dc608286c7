#pragma once

// Views from files: "IMAGE" or "IMAGE:RPCFILE" (an image with an external RPC), read through GDAL.

#include <string>

#include "satstereo/mvs/view_geometry.h"

namespace satstereo {

struct ImageSpec {
  std::string image;
  std::string rpc_file;  // empty: the image's own RPC
};

// "IMAGE:RPCFILE" is split at its last ':' unless the whole text names an existing file (a path may
// contain ':'). Throws Error(kInvalidInput) for an empty image or RPC part.
ImageSpec ParseImageSpec(const std::string& text);

// The image's size, RPC, acquisition time and sun angles. Throws Error(kIo) for a missing, unreadable
// or truncated image, Error(kMissingRpc) naming it when it has no RPC (and none is given).
ViewInfo ReadViewInfo(const ImageSpec& spec);

}  // namespace satstereo
