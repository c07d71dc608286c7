#pragma once

// GDAL's RPC transformer (GDALCreateRPCTransformerV2) as the independent reference for RpcModel.
// GDAL puts the corner of the first pixel at (0, 0): its pixels are satstereo's + kGdalRpcPixelOffset.

#include <gdal.h>
#include <gdal_alg.h>

#include <map>
#include <stdexcept>
#include <string>

#include <cpl_string.h>

#include <algorithm>
#include <cmath>

#include "satstereo/rpc/rpc_model.h"

class GdalRpcReference {
 public:
  explicit GdalRpcReference(const std::map<std::string, std::string>& items) {
    GDALAllRegister();
    CPLStringList md;
    for (const auto& [k, v] : items) md.SetNameValue(k.c_str(), v.c_str());
    GDALRPCInfoV2 info;
    if (!GDALExtractRPCInfoV2(md.List(), &info)) throw std::runtime_error("GDAL cannot read these RPC items");
    transformer_ = GDALCreateRPCTransformerV2(&info, FALSE, 0.0, nullptr);
    if (transformer_ == nullptr) throw std::runtime_error("GDAL cannot build the RPC transformer");
  }
  explicit GdalRpcReference(const std::string& image_path) : GdalRpcReference(ReadItems(image_path)) {}
  ~GdalRpcReference() { GDALDestroyRPCTransformer(transformer_); }
  GdalRpcReference(const GdalRpcReference&) = delete;
  GdalRpcReference& operator=(const GdalRpcReference&) = delete;

  // Ground to GDAL pixel (corner convention). Returns false when GDAL reports a failure.
  bool Project(double lon, double lat, double h, double* gdal_col, double* gdal_row) const {
    double x = lon, y = lat, z = h;
    int ok = 0;
    GDALRPCTransform(transformer_, TRUE, 1, &x, &y, &z, &ok);
    *gdal_col = x;
    *gdal_row = y;
    return ok != 0;
  }
  void* handle() const { return transformer_; }

  static std::map<std::string, std::string> ReadItems(const std::string& image_path) {
    GDALAllRegister();
    GDALDatasetH h = GDALOpen(image_path.c_str(), GA_ReadOnly);
    if (h == nullptr) throw std::runtime_error("GDAL cannot open " + image_path);
    std::map<std::string, std::string> items;
    for (char** md = GDALGetMetadata(h, "RPC"); md != nullptr && *md != nullptr; ++md) {
      char* key = nullptr;
      const char* value = CPLParseNameValue(*md, &key);
      if (key != nullptr) items[key] = value;
      CPLFree(key);
    }
    GDALClose(h);
    return items;
  }

 private:
  void* transformer_ = nullptr;
};

// Worst |ours + 0.5 - GDAL| over an n x n x m grid spanning the RPC's validity volume (offset +- scale
// on every axis: image corners and height extremes included).
inline double WorstDifferenceFromGdal(const satstereo::RpcModel& rpc, const GdalRpcReference& gdal, int n = 9,
                                      int m = 5) {
  double worst = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < m; ++k) {
        const double lon = rpc.lon_off + rpc.lon_scale * (-1.0 + 2.0 * i / (n - 1));
        const double lat = rpc.lat_off + rpc.lat_scale * (-1.0 + 2.0 * j / (n - 1));
        const double h = rpc.height_off + rpc.height_scale * (-1.0 + 2.0 * k / (m - 1));
        const satstereo::ImagePoint ours = rpc.Project(lon, lat, h);
        double gc = 0, gr = 0;
        if (!gdal.Project(lon, lat, h, &gc, &gr)) return INFINITY;
        worst = std::max({worst, std::abs(ours.col + satstereo::kGdalRpcPixelOffset - gc),
                          std::abs(ours.row + satstereo::kGdalRpcPixelOffset - gr)});
      }
  return worst;
}
