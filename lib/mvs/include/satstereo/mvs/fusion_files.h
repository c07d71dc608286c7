#pragma once

// The files of a fused DSM, as DESIGN.md lists them: dsm.tif (COG Float32, NaN nodata, UTM CRS),
// labels.tif (COG UInt8 with the label colour table, 0 = no data), count.tif (COG UInt16: band 1 the
// points per cell, band 2 the distinct pairs per cell), spread.tif (COG Float32: the median absolute
// deviation of the heights per cell), filled.tif (COG UInt8, 1 where hole filling set the cell; only
// when it ran) and cloud.ply (binary PLY: x y z as UTM Float64, label, confidence, intensity, residual
// and pair per point). Every file appears only when complete.

#include <string>
#include <vector>

#include "satstereo/mvs/fusion.h"
#include "satstereo/mvs/point_cloud.h"

namespace satstereo {

struct FusionFileOptions {
  bool labels = true;   // write labels.tif
  bool filled = false;  // write filled.tif
};

// Writes the rasters into `out_dir` (which must exist). Throws Error(kIo) naming the file on failure.
void WriteFusedRasters(const std::string& out_dir, const FusionGrid& grid, const FusedRasters& rasters,
                       const FusionFileOptions& options = {});

// Streams the clouds into one PLY, with a "comment crs EPSG:326zz" line. Throws Error(kIo).
void WriteCloudPly(const std::string& path, const std::vector<const PointCloud*>& clouds);

}  // namespace satstereo
