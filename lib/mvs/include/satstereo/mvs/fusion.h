#pragma once

// Median fusion of every pair's points onto one UTM grid (Facciolo et al. 2017: the per-cell median of
// all pairs' heights is what makes multi-date stereo robust to the pairs that failed somewhere), with
// the labels fused by the same median: each cell's label is the label of its median-height point, or
// optionally a vote weighted by the matching confidence. With labels, three semantic rules: ground
// points far above the local terrain are dropped, a cell's height can come from the points of its
// own label, and a crown's from an upper quantile of them.
//
// Memory is bounded by the output tile, not the AOI: points arrive as chunks (one per pair and
// processing tile) with their bounds, each loaded only while an output tile it touches is fused, and
// every finished output tile goes to a sink. The in-memory variant's sink fills whole rasters.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/core/progress.h"
#include "satstereo/geo/utm.h"
#include "satstereo/mvs/point_cloud.h"

namespace satstereo {

// A north-up UTM grid: cell (col, row) covers easting [min_e + col r, min_e + (col + 1) r) and
// northing (max_n - (row + 1) r, max_n - row r].
struct FusionGrid {
  UtmZone zone;
  double resolution_m = 0.5;
  double min_e = 0, max_n = 0;  // outer corner of cell (0, 0)
  int width = 0, height = 0;
  // GDAL geotransform (x0, dx, 0, y0, 0, -dy) and the CRS "EPSG:326zz".
  std::array<double, 6> Geotransform() const;
  std::string Crs() const;
  UtmBounds Bounds() const;
};

// The grid of resolution r whose corners are multiples of r and which covers `box`. Throws
// Error(kInvalidInput) for an empty box or a resolution <= 0, Error(kOutOfMemoryBudget) beyond
// 2^31 cells.
FusionGrid MakeFusionGrid(const UtmZone& zone, const UtmBounds& box, double resolution_m);

enum class LabelFusion {
  kMedianSample,  // the label of the median-height point of the cell
  kWeightedVote,  // the label with the largest sum of confidences (ties: more points, then smaller code)
};

struct FusionOptions {
  LabelFusion label_fusion = LabelFusion::kMedianSample;
  int min_points = 1;  // cells with fewer points stay empty
  // Rasterization radius for cells without points of their own: such a cell takes the median of the
  // points of its 8 neighbour cells when at least `min_neighbours` of them have points (CARS
  // rasterizes every cell from a one-cell radius). At the images' GSD the points of an oblique view
  // land unevenly and leave single empty cells among full ones; interpolating them costs nothing at
  // edges, which need 5 of 8 neighbours (a straight edge has 3 or 5 on one side, never across).
  // Counted in FusionSummary::cells_from_neighbours; their `count` stays 0. 0 (or 9): off.
  int min_neighbours = 5;
  // Height support: a cell with fewer than `support_below` points of its own takes the median height
  // of the points of its 3 x 3 neighbourhood (its own included); its label, count and pairs stay its
  // own, `mad` is that of the support. Where the points are sparse (a few per cell: one pair, or the
  // ZY-3 views at their GSD) one cell's median is mostly noise, and 9 cells' is a robust estimate at
  // a cell of resolution. 0: off (each cell its own points).
  int support_below = 0;
  // Per-pair co-registration: each pair's own DSM is registered (eval's RegisterDsm: horizontal search
  // within max_shift_m, then the median height offset) to the median DSM of all pairs over the central
  // registration_window_cells x registration_window_cells cells, and its points are moved by the
  // result before fusion.
  bool co_register = false;
  double max_shift_m = 3.0;
  int registration_window_cells = 1024;
  // Hole filling: an empty cell enclosed by valid cells, with one within max_hole_cells on both
  // sides along at least 2 of the 4 grid lines through it (the row, the column, the diagonals), takes
  // the lowest of the valid cells found in the 8 directions (the holes of stereo are mostly occluded
  // ground beside something taller) and that cell's label; filled cells are flagged in `filled`.
  // Nothing is extrapolated beyond the edge of the data: a cell beside a straight edge or outside a
  // corner has valid cells on one side of every line.
  bool fill_holes = false;
  int max_hole_cells = 10;
  // Ground filter: points whose label is in ground_labels (US3D / LAS 2) are dropped when they stand
  // more than ground_max_above_m above the local terrain: the median, over about ground_window_m,
  // of the lower quartiles of blocks of cells' ground-point medians. A ground pixel that took a roof's
  // disparity (census fattening at a wall, or occluded ground matched to the wall) gives a point at
  // roof height thrown beside the building, where other pairs saw little of the ground; its label
  // says it belongs on the ground. Where too few cells have ground points the terrain is unknown and
  // nothing is dropped. Counted in FusionSummary::ground_points_dropped. Empty: off.
  std::vector<std::uint8_t> ground_labels;
  double ground_max_above_m = 1.0;
  double ground_window_m = 20.0;
  // The height of a cell from the points of its fused label only, when it has labelled points: a
  // ground cell keeps its ground points' height when a wall's points at roof height land in it too,
  // a crown keeps its tree points' height over the ground points under its edge.
  bool height_from_label = false;
  // Canopy (with height_from_label): a cell whose fused label is in canopy_labels (US3D / LAS 5, high
  // vegetation) takes the canopy_quantile of its label's heights instead of their median. A crown is
  // porous and steep: its points spread through the crown and down its flanks, which the oblique views
  // see, and the surface model is its top. Empty: off.
  std::vector<std::uint8_t> canopy_labels;
  double canopy_quantile = 0.8;
  int tile_cells = 512;  // output tile side
  bool Check(std::string* why) const;
};

// A source of points: bounds of the points it holds (after nothing is moved) and how to get them.
// In memory: `cloud` is set. On disk: `load` reads them (called once per output tile they touch, from
// any thread).
struct CloudChunk {
  UtmBounds bounds;
  std::shared_ptr<const PointCloud> cloud;
  std::function<std::shared_ptr<const PointCloud>()> load;
};
CloudChunk InMemoryChunk(std::shared_ptr<const PointCloud> cloud);

// One pair's registration to the median DSM.
struct PairShift {
  std::uint16_t pair_id = 0;
  double dx_m = 0, dy_m = 0, dz_m = 0;  // added to easting and northing, subtracted from heights
  std::int64_t cells = 0;               // cells the estimate used
  bool applied = false;
};

// The fused rasters of one window of the grid (the whole grid for FuseInMemory).
struct FusedRasters {
  int col0 = 0, row0 = 0;      // the window's first cell in the grid
  Image<float> dsm;            // median height, NaN where empty
  Image<std::uint8_t> labels;  // kNoLabel where empty
  Image<std::uint16_t> count;  // points per cell (saturating)
  Image<std::uint8_t> pairs;   // distinct pairs per cell
  Image<float> mad;            // median absolute deviation of the heights from the height, NaN where empty
  Image<std::uint8_t> filled;  // 1 where hole filling set the cell
};

struct FusionSummary {
  std::int64_t points_in = 0;    // points that fell on the grid
  std::int64_t cells_valid = 0;  // cells with a height (filled ones included)
  std::int64_t cells_filled = 0;
  std::int64_t cells_from_neighbours = 0;  // see FusionOptions::min_neighbours
  std::int64_t ground_points_dropped = 0;  // see FusionOptions::ground_labels (in the tiles' cores)
  std::int64_t cells_total = 0;
  int tiles = 0;
  std::vector<PairShift> shifts;  // with co_register
  double seconds = 0;
};

// A window of cells of the grid.
struct CellWindow {
  int col0 = 0, row0 = 0, width = 0, height = 0;
};

// The output tiles of fusion (FusionOptions::tile_cells square, the last row and column cut to the
// grid), row major: tile t is at (t % tiles_x, t / tiles_x).
std::vector<CellWindow> FusionTiles(const FusionGrid& grid, const FusionOptions& options);

// The ground whose points can change a tile: the tile, the halo its neighbourhood rules read
// (neighbour cells, hole filling, the ground filter's terrain) and the co-registration margin. A
// chunk whose bounds miss it is never read for the tile.
UtmBounds FusionTileReach(const FusionGrid& grid, const CellWindow& tile, const FusionOptions& options);

// Each pair's registration to the all-pairs median over the central registration window
// (FusionOptions::co_register); empty when co_register is off.
std::vector<PairShift> RegisterPairShifts(const FusionGrid& grid, const std::vector<CloudChunk>& chunks,
                                          const FusionOptions& options);

// What one output tile adds to a FusionSummary.
struct FusedTileCounts {
  std::int64_t points_in = 0, cells_valid = 0, cells_filled = 0, cells_from_neighbours = 0;
  std::int64_t ground_points_dropped = 0;
};

// One output tile of FuseClouds, the same to the bit (the pairs moved by `shifts`, those of
// RegisterPairShifts). Throws as FuseClouds.
FusedRasters FuseTile(const FusionGrid& grid, const CellWindow& tile, const std::vector<CloudChunk>& chunks,
                      const std::vector<PairShift>& shifts, const FusionOptions& options,
                      FusedTileCounts* counts = nullptr);

// Called once per finished output tile, one call at a time.
using FusedTileSink = std::function<void(const FusedRasters& tile)>;

// Fuses the chunks onto the grid, output tile by output tile (OpenMP over tiles). The result does not
// depend on the order of the chunks nor on the thread count. Throws Error(kInvalidInput) for bad
// options or a chunk of another UTM zone, Error(kCancelled) when the progress callback asks.
FusionSummary FuseClouds(const FusionGrid& grid, const std::vector<CloudChunk>& chunks, const FusionOptions& options,
                         const FusedTileSink& sink, const Progress& progress = {});

// The same into whole-grid rasters.
FusedRasters FuseInMemory(const FusionGrid& grid, const std::vector<CloudChunk>& chunks,
                          const FusionOptions& options = {}, FusionSummary* summary = nullptr,
                          const Progress& progress = {});

}  // namespace satstereo
