#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/eval/dsm_metrics.h"

namespace satstereo {

// The visibility bound of a synthetic scene for one run: which ground-truth cells both views of at
// least one of the run's pairs see, which at least two views see, and which both views of a pair see
// in sunlight (outside the cast shadows of both images' dates).
struct VisibilityMaps {
  Image<std::uint8_t> seen_by_pair, seen_by_two;    // on the ground truth's grid, 1 where seen
  Image<std::uint8_t> sunlit_by_pair;               // 1 where seen by a pair and sunlit in both; empty without maps
  std::vector<std::string> views;                   // the manifest's view names
  std::vector<std::string> images;                  // their images' file names
  std::vector<Image<std::uint8_t>> seen_by_view;    // each view's map, non-zero where it sees the cell
  std::vector<Image<std::uint8_t>> sunlit_by_view;  // each view's sunlit map; none when a view has none
  std::vector<std::array<int, 2>> pairs;            // the run's pairs, as indices into `views`
  DsmVisibility view() const { return {seen_by_pair.view(), seen_by_two.view(), sunlit_by_pair.view()}; }
  // The view whose image has the file name of `image` (a path, or a run's IMAGE:RPCFILE); -1 for none.
  int ViewOfImage(const std::string& image) const;
};

// Reads `manifest` (satstereo synth's manifest.json: each view's "visible" map, and its "sunlit" map
// when every view has one: manifests made before they were written have none) and the pairs of
// `run_report` (a run's report.json: its selected pairs, their images matched to the manifest's views
// by file name). An empty `run_report` counts every pair of views. Throws Error(kInvalidInput) when a
// manifest has no visibility maps (made before they were written), a pair's image is not one of its
// views or the maps differ in size; Error(kIo) for unreadable files.
VisibilityMaps ReadVisibilityMaps(const std::string& manifest, const std::string& run_report);

}  // namespace satstereo
