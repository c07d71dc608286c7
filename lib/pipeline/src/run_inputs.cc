#include "run_inputs.h"

#include <sys/resource.h>

namespace satstereo::internal {

RunInputs LoadRunInputs(const PipelineConfig& config) {
  RunInputs in;
  for (const std::string& text : config.images) {
    in.specs.push_back(ParseImageSpec(text));
    in.views.push_back(ReadViewInfo(in.specs.back()));
  }
  if (!config.dem.empty()) {
    in.dem = std::make_unique<DsmSurface>(config.dem);
    if (!config.geoid.empty()) in.geoid = std::make_unique<GeoidGrid>(config.geoid);
  }
  return in;
}

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

}  // namespace satstereo::internal
