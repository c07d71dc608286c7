#pragma once

// What every stage process reads from the configuration: the views (RPC, size, date) and the DEM and
// geoid when given. Cheap to read again in each process: GDAL opens the files, no pixels are read.

#include <memory>
#include <vector>

#include "satstereo/geo/geoid.h"
#include "satstereo/io/dsm_surface.h"
#include "satstereo/mvs/view_files.h"
#include "satstereo/pipeline/pipeline_config.h"

namespace satstereo::internal {

struct RunInputs {
  std::vector<ImageSpec> specs;
  std::vector<ViewInfo> views;
  std::unique_ptr<DsmSurface> dem;
  std::unique_ptr<GeoidGrid> geoid;
};

RunInputs LoadRunInputs(const PipelineConfig& config);

// The process's peak resident memory so far, in MB.
double PeakRssMb();

}  // namespace satstereo::internal
