#pragma once

// Flat regions: water is level, and stereo cannot see it. Its texture (waves, glint) changes between
// the dates and the views, so a pair matches it at random or drags in the disparity of its banks,
// and its cells scatter metres around the surface. Each connected region of fused cells whose label
// is listed (US3D / LAS 9, water) takes one height, the median of its cells' heights: most of a
// river's cells are wrong, but not the same way (docs/tuning.md has what it gains).

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "satstereo/core/schema.h"
#include "satstereo/core/streamed_median.h"
#include "satstereo/mvs/fusion.h"

namespace satstereo {

struct FlatRegionOptions {
  std::vector<std::uint8_t> labels;
  int min_cells = 400;
  bool Check(std::string* why) const;

  // Water (US3D 9) levelled: the pipeline's setting with label images.
  static FlatRegionOptions Water();

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"labels", "", 1, 255,
                "each connected region of fused cells of one of these labels takes the median height of its "
                "cells; []: off"},
          o.labels);
    visit(Field{"min_cells", "cells", 1, kUnbounded,
                "smaller regions keep their heights (a pond of a few cells: its median is its cells')"},
          o.min_cells);
  }
};

struct FlatRegionSummary {
  int regions = 0;             // regions flattened
  std::int64_t cells = 0;      // cells they hold
  std::vector<float> heights;  // each region's height, in the order of their first cell (row major)

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"regions", "", 0, 0, "regions flattened"}, o.regions);
    visit(Field{"cells", "", 0, 0, "cells they hold"}, o.cells);
    visit(Field{"heights", "m", 0, 0, "each region's height, in the order of their first cell"}, o.heights);
  }
};

// Sets the height of every cell of each connected region (8-neighbours) of the listed labels with at
// least min_cells cells to the region's median height; labels, counts and the rest stay. Throws
// Error(kInvalidInput) for bad options.
FlatRegionSummary FlattenRegions(const FlatRegionOptions& options, FusedRasters* rasters);

// The same over a grid held in tiles (FusedRasters with col0 / row0, tiling the grid without gaps or
// overlaps), for grids that never sit in memory whole. Each step visits the tiles in any order:
// Scan() every tile, Join() once, Refine() every tile for which NeedsRefine() says so, Resolve() once,
// then Apply() to every tile. The result is FlattenRegions' on the mosaic, to the bit; memory is one
// tile, the tiles' edges, and per region a histogram of its heights (StreamedMedian), not its heights.
class TiledFlatRegions {
 public:
  // Throws Error(kInvalidInput) for bad options.
  TiledFlatRegions(const FlatRegionOptions& options, int grid_width);
  void Scan(const FusedRasters& tile);
  // Joins the tiles' components into regions across their edges.
  void Join();
  // Whether the tile at (col0, row0) holds cells of a region large enough to be levelled.
  bool NeedsRefine(int col0, int row0) const;
  void Refine(const FusedRasters& tile);
  // Throws Error(kInvalidInput) when a tile that needed it was not refined.
  FlatRegionSummary Resolve();
  void Apply(FusedRasters* tile) const;

 private:
  struct Component {
    std::int64_t cells = 0;
    std::int64_t first_cell = 0;  // row-major index in the grid
    std::uint8_t label = 0;
    StreamedMedian heights;  // finite heights
  };
  struct TileEdges {
    int col0 = 0, row0 = 0, width = 0, height = 0;
    int first_component = 0, components = 0;
    bool needs_refine = false;
    // Component ids (-1: none) along the edges: top and bottom rows, left and right columns.
    std::vector<int> top, bottom, left, right;
  };
  // Labels the tile's components (8-neighbours, same listed label), ids from `first`; -1 elsewhere.
  std::vector<int> LabelComponents(const FusedRasters& tile, int first, std::vector<Component>* found) const;
  const TileEdges& EdgesOf(int col0, int row0) const;
  bool Levelled(int root) const;
  int Find(int id) const;
  void Union(int a, int b);

  FlatRegionOptions options_;
  int grid_width_ = 0;
  std::vector<Component> components_;
  mutable std::vector<int> parent_;
  std::vector<TileEdges> tiles_;
  std::map<std::pair<int, int>, std::size_t> tile_at_;  // (col0, row0) -> index in tiles_
  bool joined_ = false;
  std::vector<float> level_;  // per root after Resolve(): NaN when the region keeps its heights
};

}  // namespace satstereo
