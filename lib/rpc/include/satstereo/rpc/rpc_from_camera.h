#pragma once

#include <functional>
#include <string>

#include "satstereo/core/schema.h"
#include "satstereo/geo/local_enu_frame.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// The ground volume an RPC is fitted over: a longitude / latitude box and an ellipsoidal height range.
struct GroundVolume {
  double min_lon_deg = 0, max_lon_deg = 0;
  double min_lat_deg = 0, max_lat_deg = 0;
  double min_h_m = 0, max_h_m = 0;
  bool Check(std::string* why) const;
};

struct RpcFitOptions {
  int grid_size = 21;        // fit points per horizontal axis of the volume
  int height_levels = 11;    // fit heights
  int check_grid_size = 30;  // check points (offset from the fit grid) per horizontal axis
  int check_height_levels = 14;
  int reweighting_iterations = 3;  // Tao & Hu: reweight the linear problem by 1 / denominator
  double regularization = 1e-12;   // Tikhonov weight on the non-constant coefficients (normalized units)
  // Offsets and scales that the NITF RPC00B TRE holds exactly (integer pixels and metres, 1e-4
  // degree; scales rounded up so that the volume stays within [-1, 1]), so that writing the model
  // into a NITF changes only the 7th digit of its coefficients.
  bool rpc00b_normalization = false;
  bool Check(std::string* why) const;
};

struct RpcFitSummary {
  double rms_px = 0.0;  // |RPC(p) - camera(p)| over the check grid
  double max_px = 0.0;
  int num_fit_points = 0;
  int num_check_points = 0;
  std::string BriefReport() const;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"rms_px", "px", 0, 0, "|RPC(p) - camera(p)| over the check grid"}, o.rms_px);
    visit(Field{"max_px", "px", 0, 0, "its largest"}, o.max_px);
    visit(Field{"num_fit_points", "", 0, 0, "ground points fitted"}, o.num_fit_points);
    visit(Field{"num_check_points", "", 0, 0, "ground points checked"}, o.num_check_points);
  }
};

// Fits the RPC00B model of any ground-to-image camera over a volume ("terrain-independent" RPC
// generation, Tao & Hu 2001): a 3-D grid of ground points projected through `camera`, offsets and
// scales from the volume and the projected extent, then the 2 x 39 coefficients by linear least
// squares with Tikhonov regularization, reweighted by the denominators. Throws Error(kInvalidInput) for
// a bad volume or options, Error(kDegenerateGeometry) when the camera returns non-finite pixels or the
// solve is singular.
RpcModel FitRpcToCamera(const std::function<ImagePoint(const GeodeticPoint&)>& camera, const GroundVolume& volume,
                        const RpcFitOptions& options = {}, RpcFitSummary* summary = nullptr);

}  // namespace satstereo
