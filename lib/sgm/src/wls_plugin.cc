// libsatstereo_wls.so: OpenCV ximgproc's DisparityWLSFilter behind the C entry point that ApplyWls
// looks up (wls_plugin.h).

#include "wls_plugin.h"

#include <cstdio>
#include <exception>
#include <opencv2/core.hpp>
#include <opencv2/ximgproc/disparity_filter.hpp>

extern "C" __attribute__((visibility("default"))) int satstereo_wls_filter_v1(
    const satstereo::internal::WlsPluginCall* call, char* error, std::size_t error_size) {
  try {
    const int w = call->width, h = call->height;
    const cv::Mat left16(h, w, CV_32F, const_cast<float*>(call->left16));
    const cv::Mat right16(h, w, CV_32F, const_cast<float*>(call->right16));
    const cv::Mat guide(h, w, CV_8U, const_cast<std::uint8_t*>(call->guide),
                        static_cast<std::size_t>(call->guide_stride));
    auto wls = cv::ximgproc::createDisparityWLSFilterGeneric(true);
    wls->setLambda(call->lambda);
    wls->setSigmaColor(call->sigma_color);
    wls->setLRCthresh(call->lr_threshold16);
    wls->setDepthDiscontinuityRadius(call->discontinuity_radius);
    cv::Mat filtered(h, w, CV_32F, call->filtered);
    wls->filter(left16, guide, filtered, right16, cv::Rect(0, 0, w, h));
    if (filtered.data != reinterpret_cast<uchar*>(call->filtered)) {  // OpenCV chose its own buffer
      cv::Mat out(h, w, CV_32F, call->filtered);
      filtered.convertTo(out, CV_32F);
    }
    return 0;
  } catch (const std::exception& e) {
    std::snprintf(error, error_size, "%s", e.what());
    return 1;
  }
}
