#pragma once

// Median fusion of every pair's points onto one map grid (Facciolo et al. 2017: the per-cell median of
// all pairs' heights is what makes multi-date stereo robust to the pairs that failed somewhere), where
// the scene changed between the dates optionally the latest state's (change_policy), with
// the labels fused by the same median: each cell's label is the label of its median-height point, or
// optionally a vote weighted by the matching confidence. With labels, three semantic rules: ground
// points far above the local terrain are dropped, a cell's height can come from the points of its
// own label, and a crown's from an upper quantile of them. Every cell gets bounds of its height's
// error from HeightUncertaintyModel.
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
#include "satstereo/core/schema.h"
#include "satstereo/geo/projected_crs.h"
#include "satstereo/mvs/point_cloud.h"

namespace satstereo {

// A north-up grid of a projected CRS (UTM by default): cell (col, row) covers easting
// [min_e + col r, min_e + (col + 1) r) and northing (max_n - (row + 1) r, max_n - row r].
struct FusionGrid {
  ProjectedCrs crs;
  double resolution_m = 0.5;
  double min_e = 0, max_n = 0;  // outer corner of cell (0, 0)
  int width = 0, height = 0;
  // GDAL geotransform (x0, dx, 0, y0, 0, -dy) and the CRS, "EPSG:326zz" or the code given.
  std::array<double, 6> Geotransform() const;
  std::string Crs() const;
  MapBounds Bounds() const;

  // The CRS is written as its EPSG code by whoever writes a grid (plan_json.h).
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"epsg", "", 0, 0, "the grid's projected CRS"}, o.crs);
    visit(Field{"resolution_m", "m", 0, 0, "cell side"}, o.resolution_m);
    visit(Field{"min_e", "m", 0, 0, "easting of the grid's west edge"}, o.min_e);
    visit(Field{"max_n", "m", 0, 0, "northing of its north edge"}, o.max_n);
    visit(Field{"width", "cells", 0, 0, "columns"}, o.width);
    visit(Field{"height", "cells", 0, 0, "rows"}, o.height);
  }
};

// The grid of resolution r whose corners are multiples of r and which covers `box`. Throws
// Error(kInvalidInput) for an empty box or a resolution <= 0, Error(kOutOfMemoryBudget) beyond
// 2^31 cells.
FusionGrid MakeFusionGrid(const ProjectedCrs& crs, const MapBounds& box, double resolution_m);

enum class LabelFusion {
  kMedianSample,  // the label of the median-height point of the cell
  kWeightedVote,  // the label with the largest sum of confidences (ties: more points, then smaller code)
};
template <>
struct EnumNames<LabelFusion> {
  static constexpr EnumEntry<LabelFusion> kValues[] = {{LabelFusion::kMedianSample, "median"},
                                                       {LabelFusion::kWeightedVote, "vote"}};
};

// What a cell whose heights changed between the dates takes (FusionOptions::change_policy).
enum class ChangePolicy {
  kMedian,  // the median of all its heights, as if nothing changed
  kLatest,  // the median of the latest group's
  kMode,    // the median of the group seen by most pairs (ties: the latest)
};
template <>
struct EnumNames<ChangePolicy> {
  static constexpr EnumEntry<ChangePolicy> kValues[] = {
      {ChangePolicy::kMedian, "median"}, {ChangePolicy::kLatest, "latest"}, {ChangePolicy::kMode, "mode"}};
};

struct FusionOptions {
  LabelFusion label_fusion = LabelFusion::kMedianSample;
  int min_points = 1, min_neighbours = 5, support_below = 0;
  bool co_register = false;
  double max_shift_m = 3.0;
  int registration_window_cells = 1024;
  bool fill_holes = false;
  int max_hole_cells = 10;
  std::vector<std::uint8_t> ground_labels;
  double ground_max_above_m = 1.0, ground_window_m = 20.0;
  bool height_from_label = false;
  std::vector<std::uint8_t> canopy_labels;
  double canopy_quantile = 0.8;
  double pair_agreement_m = 0;
  ChangePolicy change_policy = ChangePolicy::kMedian;
  double change_min_m = 3.0;
  int change_min_pairs = 1;
  int change_min_side_cells = 5;
  double max_uncertainty_m = 0;
  int tile_cells = 512;
  bool Check(std::string* why) const;

  // The semantic fusion of satstereo's pipeline: labels by the confidence-weighted vote, heights from a
  // 3 x 3 support below 6 points, holes of up to 40 cells when filling is asked for, ground (2) more
  // than 1 m above the terrain dropped, heights from the cell's label, crowns (5) from the 0.8
  // quantile. Without labels only the support and the hole size act. docs/tuning.md has the figures.
  static FusionOptions Semantic();

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"label_fusion", "", 0, 0,
                "median: the label of the cell's median-height point; vote: the label with the largest sum of "
                "matching confidences (ties: more points, then the smaller code)"},
          o.label_fusion);
    visit(Field{"min_points", "points", 1, kUnbounded, "cells with fewer points stay empty"}, o.min_points);
    visit(Field{"min_neighbours", "cells", 0, 9,
                "a cell without points of its own takes the median of its 8 neighbours' points when at least this "
                "many have points (5 keeps edges: a straight edge has 3 or 5 on one side); 0 or 9: off"},
          o.min_neighbours);
    visit(Field{"support_below", "points", 0, 65535,
                "a cell with fewer points of its own takes the median height of its 3 x 3 neighbourhood's points "
                "(its label, count and pairs stay its own); 0: off"},
          o.support_below);
    visit(Field{"co_register", "", 0, 0,
                "register each pair's own DSM to the median DSM of all pairs (horizontal search, then the median "
                "height offset) and move its points by the result before fusion"},
          o.co_register);
    visit(Field{"max_shift_m", "m", kAboveZero, kUnbounded, "co_register's horizontal search radius"}, o.max_shift_m);
    visit(Field{"registration_window_cells", "cells", 16, kUnbounded,
                "co_register estimates each shift over the central N x N cells"},
          o.registration_window_cells);
    visit(Field{"fill_holes", "", 0, 0,
                "an empty cell enclosed by valid cells (within max_hole_cells on both sides along 2 of its 4 grid "
                "lines) takes the lowest valid cell of the 8 directions and its label; flagged in filled.tif",
                "--fill-holes"},
          o.fill_holes);
    visit(Field{"max_hole_cells", "cells", 1, kUnbounded, "fill_holes looks this far along each line"},
          o.max_hole_cells);
    visit(Field{"ground_labels", "", 0, 255,
                "points of these labels more than ground_max_above_m above the local terrain are dropped (ground "
                "pixels that took a roof's disparity); []: off"},
          o.ground_labels);
    visit(Field{"ground_max_above_m", "m", 0, 1e4,
                "the ground filter's height above the terrain: the median, over ground_window_m, of the lower "
                "quartiles of blocks of cells' ground-point medians"},
          o.ground_max_above_m);
    visit(Field{"ground_window_m", "m", kAboveZero, 1e4, "the ground filter's terrain window"}, o.ground_window_m);
    visit(Field{"height_from_label", "", 0, 0,
                "a cell's height from the points of its fused label only, when it has some (a ground cell keeps "
                "its ground height when a wall's points land in it)"},
          o.height_from_label);
    visit(Field{"canopy_labels", "", 0, 255,
                "with height_from_label, cells of these labels take the canopy_quantile of their label's heights, "
                "not the median: a crown's points spread down its flanks; []: off"},
          o.canopy_labels);
    visit(Field{"canopy_quantile", "", 0, 1, "the quantile of a crown's heights"}, o.canopy_quantile);
    visit(Field{"pair_agreement_m", "m", 0, 1e4,
                "a cell seen by several pairs takes its height from the pairs whose median height lies within this "
                "of another pair's, when some do (a third view confirms a pair; lone pairs are outvoted "
                "no more); 0: off"},
          o.pair_agreement_m);
    visit(Field{"change_policy", "", 0, 0,
                "where a cell's pairs see two groups of heights that split by date (the earlier pairs all in one, "
                "the later all in the other; change.tif): median keeps the median of all, latest takes the latest "
                "group's, mode the group of most pairs"},
          o.change_policy);
    visit(Field{"change_min_m", "m", kAboveZero, 1e4,
                "two groups of a cell's pair medians are a change when the gap between them is at least this, and "
                "wider than each group"},
          o.change_min_m);
    visit(Field{"change_min_pairs", "pairs", 1, 255, "each group of a change needs at least this many pairs"},
          o.change_min_pairs);
    visit(Field{"change_min_side_cells", "cells", 1, 255,
                "a change stays only where a square of this side of changed cells covers it (an opening): lone "
                "cells and thin lines that split by date by chance are edges and occlusions, not constructions"},
          o.change_min_side_cells);
    visit(Field{"max_uncertainty_m", "m", 0, 1e4,
                "dsm.tif keeps only the cells whose 68 % bound of |height error| (uncertainty.tif's band 1) is below "
                "this; 0: all",
                "--max-uncertainty"},
          o.max_uncertainty_m);
    visit(Field{"tile_cells", "cells", 16, kUnbounded, "side of an output tile of fusion"}, o.tile_cells);
  }
};

// A source of points: bounds of the points it holds (after nothing is moved) and how to get them.
// In memory: `cloud` is set. On disk: `load` reads them (called once per output tile they touch, from
// any thread).
struct CloudChunk {
  MapBounds bounds;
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

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"pair", "", 0, 0, "the pair's id"}, o.pair_id);
    visit(Field{"dx_m", "m", 0, 0, "added to eastings"}, o.dx_m);
    visit(Field{"dy_m", "m", 0, 0, "added to northings"}, o.dy_m);
    visit(Field{"dz_m", "m", 0, 0, "subtracted from heights"}, o.dz_m);
    visit(Field{"cells", "", 0, 0, "cells the estimate used"}, o.cells);
    visit(Field{"applied", "", 0, 0, "the pair was moved"}, o.applied);
  }
};

// The fused rasters of one window of the grid (the whole grid for FuseInMemory).
struct FusedRasters {
  int col0 = 0, row0 = 0;      // the window's first cell in the grid
  Image<float> dsm;            // median height, NaN where empty
  Image<std::uint8_t> labels;  // kNoLabel where empty
  Image<std::uint16_t> count;  // points per cell (saturating)
  Image<std::uint8_t> pairs;   // distinct pairs per cell
  Image<float> mad;            // median absolute deviation of the heights from the height, NaN where empty
  Image<float> ortho;          // median intensity of the cell's points (their left image's), NaN where empty
  Image<std::uint8_t> filled;  // 1 where hole filling set the cell
  // The 68 % and 90 % bounds of the cell's |height error| (HeightUncertaintyModel), NaN where empty.
  Image<float> bound68, bound90;
  // YYYYMMDD of the first pair that sees the latest group of a changed cell, 0 where none (only with a
  // change_policy other than median).
  Image<std::uint32_t> change;
  // The median base-to-height ratio (FusionPairs::BaseToHeight) of the pairs of the cell's points, NaN
  // where unknown or empty: the bounds' geometry.
  Image<float> base_to_height;
};

struct FusionSummary {
  std::int64_t points_in = 0;    // points that fell on the grid
  std::int64_t cells_valid = 0;  // cells with a height (filled ones included)
  std::int64_t cells_filled = 0;
  std::int64_t cells_from_neighbours = 0;   // see FusionOptions::min_neighbours
  std::int64_t ground_points_dropped = 0;   // see FusionOptions::ground_labels (in the tiles' cores)
  std::int64_t cells_changed = 0;           // see FusionOptions::change_policy
  std::int64_t cells_over_uncertainty = 0;  // emptied by FusionOptions::max_uncertainty_m
  std::int64_t cells_total = 0;
  int tiles = 0;
  std::vector<PairShift> shifts;  // with co_register
  double seconds = 0;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"points_in", "", 0, 0, "points that fell on the grid"}, o.points_in);
    visit(Field{"cells_valid", "", 0, 0, "cells with a height (filled ones included)"}, o.cells_valid);
    visit(Field{"cells_filled", "", 0, 0, "cells fill_holes filled"}, o.cells_filled);
    visit(Field{"cells_from_neighbours", "", 0, 0, "cells from their neighbours' points (min_neighbours)"},
          o.cells_from_neighbours);
    visit(Field{"ground_points_dropped", "", 0, 0, "ground points above the terrain (ground_labels)"},
          o.ground_points_dropped);
    visit(Field{"cells_changed", "", 0, 0, "cells whose heights changed between the dates (change_policy)"},
          o.cells_changed);
    visit(Field{"cells_over_uncertainty", "", 0, 0, "cells emptied by max_uncertainty_m"}, o.cells_over_uncertainty);
    visit(Field{"cells_total", "", 0, 0, "the grid's"}, o.cells_total);
    visit(Field{"tiles", "", 0, 0, "output tiles"}, o.tiles);
    visit(Field{"shifts", "", 0, 0, "each pair's shift (co_register)"}, o.shifts);
    visit(Field{"seconds", "s", 0, 0, "fusion's time"}, o.seconds);
  }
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
MapBounds FusionTileReach(const FusionGrid& grid, const CellWindow& tile, const FusionOptions& options);

// Each pair's registration to the all-pairs median over the central registration window
// (FusionOptions::co_register); empty when co_register is off.
std::vector<PairShift> RegisterPairShifts(const FusionGrid& grid, const std::vector<CloudChunk>& chunks,
                                          const FusionOptions& options);

// What one output tile adds to a FusionSummary.
struct FusedTileCounts {
  std::int64_t points_in = 0, cells_valid = 0, cells_filled = 0, cells_from_neighbours = 0;
  std::int64_t ground_points_dropped = 0, cells_changed = 0, cells_over_uncertainty = 0;

  // The counts of several tiles, summed.
  FusedTileCounts& operator+=(const FusedTileCounts& tile) {
    points_in += tile.points_in;
    cells_valid += tile.cells_valid;
    cells_filled += tile.cells_filled;
    cells_from_neighbours += tile.cells_from_neighbours;
    ground_points_dropped += tile.ground_points_dropped;
    cells_changed += tile.cells_changed;
    cells_over_uncertainty += tile.cells_over_uncertainty;
    return *this;
  }

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"points_in", "", 0, 0, "points that fell on the tiles"}, o.points_in);
    visit(Field{"cells_valid", "", 0, 0, "cells with a height"}, o.cells_valid);
    visit(Field{"cells_filled", "", 0, 0, "cells fill_holes filled"}, o.cells_filled);
    visit(Field{"cells_from_neighbours", "", 0, 0, "cells from their neighbours' points"}, o.cells_from_neighbours);
    visit(Field{"ground_points_dropped", "", 0, 0, "ground points above the terrain"}, o.ground_points_dropped);
    visit(Field{"cells_changed", "", 0, 0, "cells whose heights changed between the dates"}, o.cells_changed);
    visit(Field{"cells_over_uncertainty", "", 0, 0, "cells emptied by max_uncertainty_m"}, o.cells_over_uncertainty);
  }
};

// What fusion knows of each pair, by pair id (a shorter list: the others unknown).
struct FusionPairs {
  // Acquisition, UTC days since 1970, the mean of its two views' (NaN: unknown). A change needs the
  // dates of its pairs (FusionOptions::change_policy).
  std::vector<double> days;
  // The angle between its two rays at the AOI's centre (NaN: unknown): the height bounds' geometry.
  std::vector<double> intersection_deg;
  double Day(std::uint16_t pair) const;
  // 2 tan(angle / 2), NaN when unknown.
  double BaseToHeight(std::uint16_t pair) const;
};

// One output tile of FuseClouds, the same to the bit (the pairs moved by `shifts`, those of
// RegisterPairShifts). Throws as FuseClouds.
FusedRasters FuseTile(const FusionGrid& grid, const CellWindow& tile, const std::vector<CloudChunk>& chunks,
                      const std::vector<PairShift>& shifts, const FusionPairs& pairs, const FusionOptions& options,
                      FusedTileCounts* counts = nullptr);

// Called once per finished output tile, one call at a time.
using FusedTileSink = std::function<void(const FusedRasters& tile)>;

// Fuses the chunks onto the grid, output tile by output tile (OpenMP over tiles). The result does not
// depend on the order of the chunks nor on the thread count. Throws Error(kInvalidInput) for bad
// options or a chunk of another CRS, Error(kCancelled) when the progress callback asks.
FusionSummary FuseClouds(const FusionGrid& grid, const std::vector<CloudChunk>& chunks, const FusionOptions& options,
                         const FusedTileSink& sink, const Progress& progress = {}, const FusionPairs& pairs = {});

// The same into whole-grid rasters.
FusedRasters FuseInMemory(const FusionGrid& grid, const std::vector<CloudChunk>& chunks,
                          const FusionOptions& options = {}, FusionSummary* summary = nullptr,
                          const Progress& progress = {}, const FusionPairs& pairs = {});

}  // namespace satstereo
