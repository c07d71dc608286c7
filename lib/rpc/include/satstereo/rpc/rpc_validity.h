#pragma once

// Where an RPC means something. Its validity volume is the ground box of its offsets and scales
// (normalized lon, lat and height within +-1). The image offsets and scales are no such bound: an RPC
// refitted to a crop keeps its scene's (s2p's Pleiades crops have SAMP_OFF 19999.5, SAMP_SCALE 512 for
// a 1024-pixel image whose every pixel localizes well), so only ground coordinates are checked.

#include <cstddef>
#include <span>

#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// Beyond this many scales from its offsets a rational polynomial gives numbers, not positions (a height
// of 1e12 m "localizes" at latitude 1e6).
inline constexpr double kFarOutsideRpcVolume = 10.0;

// The largest magnitude of the point's normalized lon, lat and height: at most 1 inside the volume.
double NormalizedReach(const RpcModel& rpc, double lon_deg, double lat_deg, double h_m);

// Throws Error(kInvalidInput) naming the first point (1-based, its coordinates, and which of them)
// farther than kFarOutsideRpcVolume scales from the volume. NaN passes (NaN in, NaN out); an
// infinity does not. Empty lon and lat spans check the heights only.
void RefuseFarOutsideVolume(const RpcModel& rpc, std::span<const double> lon_deg, std::span<const double> lat_deg,
                            std::span<const double> h_m);

}  // namespace satstereo
