#pragma once

// One output tile of fusion on disk (binary, little-endian, this library's own), between the fuse
// stage and the mosaics: its window of the grid, what it adds to the fusion summary, the key of what
// it was fused from, and its rasters. Written once, read back by the finish stage only.

#include <string>

#include "satstereo/mvs/fusion.h"

namespace satstereo {

struct FusedTileFile {
  FusedRasters rasters;
  FusedTileCounts counts;
  std::string key;  // what it was fused from (plan, options, jobs)
};

// Atomic: the file appears only when complete. Throws Error(kIo) naming the file.
void WriteFusedTileFile(const std::string& path, const FusedTileFile& tile);
// Throws Error(kIo) for a missing, truncated or foreign file.
FusedTileFile ReadFusedTileFile(const std::string& path);
// The same into `tile`, whose buffers are kept when the size is theirs: a stage that reads tile after
// tile allocates once, instead of leaving the heap of freed tiles that malloc keeps.
void ReadFusedTileFile(const std::string& path, FusedTileFile* tile);
// The counts alone (the header); throws Error(kIo) like ReadFusedTileFile.
FusedTileCounts ReadFusedTileCounts(const std::string& path);
// The key alone (the header), or "" when the file is missing or not a fused tile.
std::string ReadFusedTileKey(const std::string& path);

}  // namespace satstereo
