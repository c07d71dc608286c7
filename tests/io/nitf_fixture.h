#pragma once

#include <gdal.h>

#include <cstdio>
#include <string>

// Writes a copy of `source` (any raster) as a NITF with an USE00A image TRE (sun azimuth/elevation,
// obliquity) and a STDIDC TRE with the acquisition date, the way WorldView products carry them
// (STDI-0002 Appendix D and E field layouts). Returns false when GDAL fails.
inline bool WriteNitfWithAngles(const std::string& source, const std::string& out, double sun_az, double sun_el,
                                double obliquity, const std::string& acquisition_ccyymmddhhmmss) {
  GDALAllRegister();
  char use00a[128];
  // ANGLE_TO_NORTH(3) MEAN_GSD(5) res(1) DYNAMIC_RANGE(5) res(3) res(1) res(3) OBL_ANG(5) ROLL_ANG(6)
  // res(12) res(15) res(4) res(1) res(3) res(1) res(1) N_REF(2) REV_NUM(5) N_SEG(3) MAX_LP_SEG(6)
  // res(6) res(6) SUN_EL(5) SUN_AZ(5) = 107 characters.
  std::snprintf(use00a, sizeof(use00a), "045%05d %05d       %05.2f+00.00%37s0000000001000000            %05.1f%05.1f",
                20, 2047, obliquity, "", sun_el, sun_az);
  char stdidc[128];
  std::snprintf(stdidc, sizeof(stdidc), "%-14sWV03%-71s", acquisition_ccyymmddhhmmss.c_str(), "");
  GDALDatasetH src = GDALOpen(source.c_str(), GA_ReadOnly);
  if (src == nullptr) return false;
  const std::string tre = std::string("TRE=USE00A=") + use00a;
  const std::string file_tre = std::string("FILE_TRE=STDIDC=") + stdidc;
  const char* options[] = {tre.c_str(), file_tre.c_str(), nullptr};
  GDALDatasetH dst = GDALCreateCopy(GDALGetDriverByName("NITF"), out.c_str(), src, FALSE, const_cast<char**>(options),
                                    nullptr, nullptr);
  GDALClose(src);
  if (dst == nullptr) return false;
  GDALClose(dst);
  return true;
}
