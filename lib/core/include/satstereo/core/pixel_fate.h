#pragma once

#include <cstdint>

namespace satstereo {

// What became of a left pixel of a matched pair, from the matcher to the job's point cloud: the
// record behind a run's loss budget (PipelineConfig::diagnostics writes it per job as fate.tif).
enum class PixelFate : std::uint8_t {
  kNotMatched = 0,     // masked: no data, beyond the tile's box, or water the prior leaves out
  kLeftRight = 1,      // failed the left-right check, or its right pixel has no data
  kNotUnique = 2,      // failed the uniqueness test
  kRangeEnd = 3,       // won at the first or last disparity of its range
  kNoRange = 4,        // coarse to fine left it nothing to search
  kSpeckle = 5,        // removed as part of a speckle
  kMedian = 6,         // the median filter left it without a disparity
  kMatched = 7,        // a disparity (the matcher's last word)
  kTriangulation = 8,  // a disparity triangulation dropped (residual, angle, a ray that did not resolve)
  kLabelCheck = 9,     // a point the label consistency check dropped
  kOtherTile = 10,     // a point outside the job's core box: another job's
  kPoint = 11,         // a point of the job's cloud
};
inline constexpr int kPixelFates = 12;

// "not matched", "left-right", "not unique", "range end", "no range", "speckle", "median",
// "matched", "triangulation", "label check", "other tile", "point"; nullptr past the last.
const char* PixelFateName(PixelFate fate);

}  // namespace satstereo
