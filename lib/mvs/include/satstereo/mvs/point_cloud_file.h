#pragma once

// A point cloud on disk in its native layout (binary, little-endian structure of arrays), for the
// pipeline's per-tile results: written once, read back whole by fusion, and never by another program
// (cloud.ply is the exchange format).

#include <cstdint>
#include <string>

#include "satstereo/mvs/point_cloud.h"

namespace satstereo {

// Atomic: the file appears only when complete. Throws Error(kIo) naming the file.
void WritePointCloudFile(const std::string& path, const PointCloud& cloud);
// True when `path` is a whole point cloud file of `points` points (its header and size agree): what a
// run checks before it reuses a finished job's points.
bool PointCloudFileHolds(const std::string& path, std::int64_t points);

// Throws Error(kIo) for a missing, truncated or foreign file.
PointCloud ReadPointCloudFile(const std::string& path);
// The same into `cloud`, whose buffers are kept: a reader of many files takes fresh pages only for
// the largest.
void ReadPointCloudFile(const std::string& path, PointCloud* cloud);

}  // namespace satstereo
