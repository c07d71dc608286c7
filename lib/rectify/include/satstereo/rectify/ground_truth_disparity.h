#pragma once

#include "satstereo/core/image.h"
#include "satstereo/io/dsm_surface.h"
#include "satstereo/rectify/rectification.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// The ground-truth disparity of a rectified pair, as US3D builds it: every left rectified pixel's
// 3-D point is the first intersection of its left ray (localized through the left RPC, heights from
// above) with the DSM; projected through the right RPC into the right rectified crop, the horizontal
// difference is the disparity u_left - u_right and the vertical one v_right - v_left the residual
// parallax. NaN where the ray misses the DSM.
struct GroundTruthDisparity {
  Image<float> disparity;
  Image<float> vertical;
};
GroundTruthDisparity DisparityFromDsm(const Rectification& rect, const RpcModel& left, const RpcModel& right,
                                      const DsmSurface& dsm, double step_m = 0.25);

}  // namespace satstereo
