#pragma once

// What a job read, as a key: each view's files (its image and every file GDAL reads for it, its
// external RPC file, its label image's files: path, size and modification time) and its RPC's
// coefficients as read. A job is reused only while the fingerprints of its two views are those it
// ran with; a plan is run only while its views' fingerprints are those it was made with.

#include <string>
#include <vector>

#include "run_inputs.h"

namespace satstereo::internal {

// Hex of a 64-bit FNV-1a hash of `text`.
std::string HashHex(const std::string& text);

// One fingerprint per view of `in` (config.images order); the DEM and geoid are part of each.
std::vector<std::string> ViewFingerprints(const PipelineConfig& config, const RunInputs& in);

// The images (comma-separated) whose fingerprint in `now` is not the one in `before`, "" when none.
std::string ChangedViews(const std::vector<std::string>& images, const std::vector<std::string>& before,
                         const std::vector<std::string>& now);

// The key of a job's inputs: the fingerprints of its two views.
std::string JobInputsKey(const std::vector<std::string>& fingerprints, int first, int second);

}  // namespace satstereo::internal
