#pragma once

// The files of a fused DSM, as docs/architecture.md lists them, each band with its description and
// unit, each file with a nodata value: dsm.tif (COG Float32, NaN nodata, the run's projected CRS), labels.tif (COG
// UInt8 with the label colour table and category names, 0 = no data), count.tif (COG UInt16: band 1
// the points per cell, band 2 the distinct pairs per cell, 0 = no point), spread.tif (COG Float32:
// the median absolute deviation of the heights per cell), uncertainty.tif (COG Float32: the 68 % and
// 90 % bounds of |height error|, HeightUncertaintyModel), ortho.tif (COG Float32: the median
// intensity of the cell's points), change.tif (COG UInt32: YYYYMMDD of a change between the dates,
// 0 = none; only with a change policy), filled.tif (COG UInt8, 1 where hole filling set the cell, 0 where
// measured, 255 = no height; only when it ran), cloud.ply (binary PLY: x y z as Float64 in that CRS, label,
// confidence, intensity, residual and pair per point) and cloud.las (LAS 1.4 of the same points).
// Every file appears only when complete.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/mvs/fusion.h"
#include "satstereo/mvs/point_cloud.h"
#include "satstereo/mvs/vertical_datum.h"

namespace satstereo {

struct FusionFileOptions {
  bool labels = true;   // write labels.tif
  bool filled = false;  // write filled.tif
  bool change = false;  // write change.tif
  // The heights' datum: dsm.tif's CRS (compound for egm96) and its band's description. The heights
  // themselves are converted by the caller (GeoidOnGrid).
  VerticalDatum vertical;
};

// The rasters written window by window (FusedRasters with their col0 / row0), so that a grid larger
// than memory is written one fused tile at a time; the bytes are those of WriteFusedRasters. The
// files appear in `out_dir` (which must exist) on Commit(). Throws Error(kIo) naming the file.
class FusedRasterFiles {
 public:
  FusedRasterFiles(const std::string& out_dir, const FusionGrid& grid, const FusionFileOptions& options = {});
  ~FusedRasterFiles();
  void Write(const FusedRasters& window);
  void Commit();
  // Commit() as one task per raster, independent of each other (RunConcurrently runs them side by
  // side), the largest first. Run each once, after the last Write().
  std::vector<std::function<void()>> CommitTasks();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes the rasters of the whole grid into `out_dir`.
void WriteFusedRasters(const std::string& out_dir, const FusionGrid& grid, const FusedRasters& rasters,
                       const FusionFileOptions& options = {});

// cloud.ply, cloud by cloud: the file holds "comment crs EPSG:326zz" (the vertical datum's CRS,
// VerticalDatum::Crs) when `crs` is given.
class CloudPlyFile {
 public:
  CloudPlyFile(const std::string& path, const std::optional<ProjectedCrs>& crs, const VerticalDatum& vertical = {});
  ~CloudPlyFile();
  void Add(const PointCloud& cloud);
  void Commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// cloud.las (LAS 1.4, point format 6, 1 mm), cloud by cloud: the classification is the label's ASPRS
// class (AsprsClassOfLabel), the user data the label itself, the point source the pair, the
// intensity the left image's value (rounded, clamped to 16 bits), the GPS time (adjusted standard)
// the acquisition of the pair's left view (`pair_times_utc_days[pair]`; NaN or none: 0), confidence
// and residual as LAS 1.4 extra bytes; the CRS as a WKT1 record when `crs` is given, with its heights'
// datum (ellipsoidal heights as a COMPD_CS of the ellipsoid, CrsWkt1WithEllipsoidalHeights).
class CloudLasFile {
 public:
  CloudLasFile(const std::string& path, const std::optional<ProjectedCrs>& crs, const VerticalDatum& vertical = {},
               std::vector<double> pair_times_utc_days = {});
  ~CloudLasFile();
  void Add(const PointCloud& cloud);
  void Commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Streams the clouds into one PLY, with the CRS of the first cloud that has points. Throws Error(kIo).
void WriteCloudPly(const std::string& path, const std::vector<const PointCloud*>& clouds);

}  // namespace satstereo
