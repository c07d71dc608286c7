#include "satstereo/rpc/rpc_validity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "satstereo/core/error.h"

namespace satstereo {

double NormalizedReach(const RpcModel& rpc, double lon_deg, double lat_deg, double h_m) {
  return std::max({std::abs((lon_deg - rpc.lon_off) / rpc.lon_scale), std::abs((lat_deg - rpc.lat_off) / rpc.lat_scale),
                   std::abs((h_m - rpc.height_off) / rpc.height_scale)});
}

void RefuseFarOutsideVolume(const RpcModel& rpc, std::span<const double> lon_deg, std::span<const double> lat_deg,
                            std::span<const double> h_m) {
  const bool ground = !lon_deg.empty();
  const auto far = [](double normalized) { return std::abs(normalized) > kFarOutsideRpcVolume; };  // NaN: not far
  for (std::size_t i = 0; i < h_m.size(); ++i) {
    const bool far_h = far((h_m[i] - rpc.height_off) / rpc.height_scale);
    const bool far_ground =
        ground && (far((lon_deg[i] - rpc.lon_off) / rpc.lon_scale) || far((lat_deg[i] - rpc.lat_off) / rpc.lat_scale));
    if (!far_h && !far_ground) continue;
    char text[200];
    if (ground) {
      std::snprintf(text, sizeof(text), "point %zu (lon %.10g, lat %.10g, h %.10g)", i + 1, lon_deg[i], lat_deg[i],
                    h_m[i]);
    } else {
      std::snprintf(text, sizeof(text), "point %zu (h %.10g)", i + 1, h_m[i]);
    }
    throw Error(ErrorCategory::kInvalidInput,
                std::string(text) + " is far outside the RPC's validity volume (more than 10 times its scale from " +
                    "its offset in " + (far_h ? "height" : "lon / lat") + ")");
  }
}

}  // namespace satstereo
