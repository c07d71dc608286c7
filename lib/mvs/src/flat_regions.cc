#include "satstereo/mvs/flat_regions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "satstereo/core/check.h"
#include "satstereo/core/error.h"
#include "satstereo/core/order_statistics.h"
#include "satstereo/mvs/label_set.h"

namespace satstereo {

bool FlatRegionOptions::Check(std::string* why) const {
  // Label 0 is the empty cells' (kNoLabel): the schema's range starts at 1.
  return CheckFieldRanges(*this, why);
}

FlatRegionOptions FlatRegionOptions::Water() {
  FlatRegionOptions o;
  o.labels = {9};
  return o;
}

FlatRegionSummary FlattenRegions(const FlatRegionOptions& options, FusedRasters* rasters) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "flat regions: " + why);
  FlatRegionSummary summary;
  if (options.labels.empty()) return summary;
  const LabelSet listed(options.labels);
  FusedRasters& r = *rasters;
  const int width = r.labels.width(), height = r.labels.height();
  // Flood fill, row major: each region is found at its first cell.
  std::vector<std::uint8_t> visited(static_cast<std::size_t>(width) * height, 0);
  std::vector<std::size_t> stack, region;
  std::vector<float> heights;
  for (int y0 = 0; y0 < height; ++y0) {
    for (int x0 = 0; x0 < width; ++x0) {
      const std::size_t k0 = static_cast<std::size_t>(y0) * width + x0;
      if (visited[k0] || !listed.Contains(r.labels(x0, y0))) continue;
      const std::uint8_t label = r.labels(x0, y0);
      region.clear();
      stack.assign(1, k0);
      visited[k0] = 1;
      while (!stack.empty()) {
        const std::size_t k = stack.back();
        stack.pop_back();
        region.push_back(k);
        const int x = static_cast<int>(k % width), y = static_cast<int>(k / width);
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= width || yy >= height) continue;
            const std::size_t kk = static_cast<std::size_t>(yy) * width + xx;
            if (visited[kk] || r.labels(xx, yy) != label) continue;
            visited[kk] = 1;
            stack.push_back(kk);
          }
        }
      }
      if (static_cast<int>(region.size()) < options.min_cells) continue;
      heights.clear();
      for (const std::size_t k : region) {
        const float h = r.dsm(static_cast<int>(k % width), static_cast<int>(k / width));
        if (std::isfinite(h)) heights.push_back(h);
      }
      if (heights.empty()) continue;
      const auto level = static_cast<float>(MedianInPlace(&heights));
      for (const std::size_t k : region) {
        float& h = r.dsm(static_cast<int>(k % width), static_cast<int>(k / width));
        if (std::isfinite(h)) h = level;
      }
      ++summary.regions;
      summary.cells += static_cast<std::int64_t>(region.size());
      summary.heights.push_back(level);
    }
  }
  return summary;
}

}  // namespace satstereo

namespace satstereo {

TiledFlatRegions::TiledFlatRegions(const FlatRegionOptions& options, int grid_width)
    : options_(options), grid_width_(grid_width) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "flat regions: " + why);
}

std::vector<int> TiledFlatRegions::LabelComponents(const FusedRasters& r, int first,
                                                   std::vector<Component>* found) const {
  const LabelSet listed(options_.labels);
  const int width = r.labels.width(), height = r.labels.height();
  // A component inside the tile with fewer than min_cells cells is a whole region too small to level:
  // it gets no id (kSmall), so that the components kept grow with the regions, not the speckles.
  constexpr int kSmall = -2;
  std::vector<int> id(static_cast<std::size_t>(width) * height, -1);
  std::vector<std::size_t> stack, cells;
  std::vector<float> heights;
  int next = first;
  for (int y0 = 0; y0 < height; ++y0) {
    for (int x0 = 0; x0 < width; ++x0) {
      const std::size_t k0 = static_cast<std::size_t>(y0) * width + x0;
      if (id[k0] != -1 || !listed.Contains(r.labels(x0, y0))) continue;
      const std::uint8_t label = r.labels(x0, y0);
      bool on_edge = false;
      cells.clear();
      stack.assign(1, k0);
      id[k0] = next;
      while (!stack.empty()) {
        const std::size_t k = stack.back();
        stack.pop_back();
        cells.push_back(k);
        const int x = static_cast<int>(k % width), y = static_cast<int>(k / width);
        on_edge = on_edge || x == 0 || y == 0 || x == width - 1 || y == height - 1;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= width || yy >= height) continue;
            const std::size_t kk = static_cast<std::size_t>(yy) * width + xx;
            if (id[kk] != -1 || r.labels(xx, yy) != label) continue;
            id[kk] = next;
            stack.push_back(kk);
          }
        }
      }
      if (!on_edge && static_cast<int>(cells.size()) < options_.min_cells) {
        for (const std::size_t k : cells) id[k] = kSmall;
        continue;
      }
      if (found) {
        Component c;
        c.label = label;
        c.cells = static_cast<std::int64_t>(cells.size());
        c.first_cell = std::numeric_limits<std::int64_t>::max();
        heights.clear();
        for (const std::size_t k : cells) {
          const int x = static_cast<int>(k % width), y = static_cast<int>(k / width);
          c.first_cell = std::min(c.first_cell, std::int64_t{r.row0 + y} * grid_width_ + r.col0 + x);
          if (std::isfinite(r.dsm(x, y))) heights.push_back(r.dsm(x, y));
        }
        c.heights.Count(heights);
        found->push_back(std::move(c));
      }
      ++next;
    }
  }
  return id;
}

void TiledFlatRegions::Scan(const FusedRasters& tile) {
  if (options_.labels.empty()) return;
  if (joined_) throw Error(ErrorCategory::kInvalidInput, "flat regions: a tile scanned after Join()");
  TileEdges e;
  e.col0 = tile.col0;
  e.row0 = tile.row0;
  e.width = tile.labels.width();
  e.height = tile.labels.height();
  e.first_component = static_cast<int>(components_.size());
  const std::vector<int> id = LabelComponents(tile, e.first_component, &components_);
  e.components = static_cast<int>(components_.size()) - e.first_component;
  for (int x = 0; x < e.width; ++x) {
    e.top.push_back(id[static_cast<std::size_t>(x)]);
    e.bottom.push_back(id[static_cast<std::size_t>(e.height - 1) * e.width + x]);
  }
  for (int y = 0; y < e.height; ++y) {
    e.left.push_back(id[static_cast<std::size_t>(y) * e.width]);
    e.right.push_back(id[static_cast<std::size_t>(y) * e.width + e.width - 1]);
  }
  tile_at_[{e.col0, e.row0}] = tiles_.size();
  tiles_.push_back(std::move(e));
}

const TiledFlatRegions::TileEdges& TiledFlatRegions::EdgesOf(int col0, int row0) const {
  const auto it = tile_at_.find({col0, row0});
  if (it == tile_at_.end()) throw Error(ErrorCategory::kInvalidInput, "flat regions: a tile that was not scanned");
  return tiles_[it->second];
}

int TiledFlatRegions::Find(int id) const {
  while (parent_[static_cast<std::size_t>(id)] != id) {
    parent_[static_cast<std::size_t>(id)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(id)])];
    id = parent_[static_cast<std::size_t>(id)];
  }
  return id;
}

void TiledFlatRegions::Union(int a, int b) {
  a = Find(a);
  b = Find(b);
  if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
}

bool TiledFlatRegions::Levelled(int root) const {
  const Component& c = components_[static_cast<std::size_t>(root)];
  return c.cells >= options_.min_cells && c.heights.size() > 0;
}

void TiledFlatRegions::Join() {
  if (options_.labels.empty() || joined_) return;
  joined_ = true;
  parent_.resize(components_.size());
  for (std::size_t i = 0; i < parent_.size(); ++i) parent_[i] = static_cast<int>(i);
  // Two components meet across a tile edge where two 8-neighbour cells of one label carry them.
  const auto join = [&](const std::vector<int>& a, const std::vector<int>& b) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i] < 0) continue;
      for (long j = static_cast<long>(i) - 1; j <= static_cast<long>(i) + 1; ++j) {
        if (j < 0 || j >= static_cast<long>(b.size())) continue;
        const int other = b[static_cast<std::size_t>(j)];
        if (other >= 0 &&
            components_[static_cast<std::size_t>(a[i])].label == components_[static_cast<std::size_t>(other)].label) {
          Union(a[i], other);
        }
      }
    }
  };
  const auto join_corner = [&](int a, int b) {
    if (a >= 0 && b >= 0 &&
        components_[static_cast<std::size_t>(a)].label == components_[static_cast<std::size_t>(b)].label) {
      Union(a, b);
    }
  };
  const auto find_tile = [&](int col0, int row0) -> const TileEdges* {
    const auto it = tile_at_.find({col0, row0});
    return it == tile_at_.end() ? nullptr : &tiles_[it->second];
  };
  for (const TileEdges& t : tiles_) {
    if (const TileEdges* r = find_tile(t.col0 + t.width, t.row0)) join(t.right, r->left);
    if (const TileEdges* b = find_tile(t.col0, t.row0 + t.height)) join(t.bottom, b->top);
    if (const TileEdges* br = find_tile(t.col0 + t.width, t.row0 + t.height))
      join_corner(t.bottom.back(), br->top.front());
    for (const TileEdges& bl : tiles_) {  // the tile below and to the left: its right edge ends at t.col0
      if (bl.row0 == t.row0 + t.height && bl.col0 + bl.width == t.col0) join_corner(t.bottom.front(), bl.top.back());
    }
  }
  // Each region's cells, first cell and height histogram, gathered at its root.
  for (std::size_t i = 0; i < components_.size(); ++i) {
    const int root = Find(static_cast<int>(i));
    if (root == static_cast<int>(i)) continue;
    Component& r = components_[static_cast<std::size_t>(root)];
    Component& c = components_[i];
    r.cells += c.cells;
    r.first_cell = std::min(r.first_cell, c.first_cell);
    r.heights.Merge(c.heights);
    c.heights = StreamedMedian();
  }
  for (TileEdges& t : tiles_) {
    for (int i = t.first_component; i < t.first_component + t.components && !t.needs_refine; ++i) {
      t.needs_refine = Levelled(Find(i));
    }
  }
}

bool TiledFlatRegions::NeedsRefine(int col0, int row0) const {
  if (options_.labels.empty()) return false;
  if (!joined_) throw Error(ErrorCategory::kInvalidInput, "flat regions: NeedsRefine() before Join()");
  return EdgesOf(col0, row0).needs_refine;
}

void TiledFlatRegions::Refine(const FusedRasters& tile) {
  if (!NeedsRefine(tile.col0, tile.row0)) return;
  const TileEdges& edges = EdgesOf(tile.col0, tile.row0);
  const std::vector<int> id = LabelComponents(tile, edges.first_component, nullptr);
  // The finite heights of each of the tile's components, in one batch per component.
  std::vector<std::vector<float>> heights(static_cast<std::size_t>(edges.components));
  const int width = tile.dsm.width();
  for (std::size_t k = 0; k < id.size(); ++k) {
    const float h = tile.dsm(static_cast<int>(k % width), static_cast<int>(k / width));
    if (id[k] >= 0 && std::isfinite(h)) heights[static_cast<std::size_t>(id[k] - edges.first_component)].push_back(h);
  }
  for (int i = 0; i < edges.components; ++i) {
    const int root = Find(edges.first_component + i);
    if (Levelled(root))
      components_[static_cast<std::size_t>(root)].heights.Refine(heights[static_cast<std::size_t>(i)]);
  }
}

FlatRegionSummary TiledFlatRegions::Resolve() {
  FlatRegionSummary summary;
  if (options_.labels.empty()) return summary;
  Join();
  level_.assign(components_.size(), std::numeric_limits<float>::quiet_NaN());
  std::vector<std::pair<std::int64_t, float>> regions;  // first cell, level
  for (std::size_t i = 0; i < components_.size(); ++i) {
    if (Find(static_cast<int>(i)) != static_cast<int>(i) || !Levelled(static_cast<int>(i))) continue;
    Component& c = components_[i];
    if (c.heights.refined() != c.heights.size()) {
      throw Error(ErrorCategory::kInvalidInput, "flat regions: a tile that needed Refine() was not refined");
    }
    level_[i] = static_cast<float>(c.heights.Median());
    regions.push_back({c.first_cell, level_[i]});
    ++summary.regions;
    summary.cells += c.cells;
    c.heights = StreamedMedian();
  }
  std::sort(regions.begin(), regions.end());
  for (const auto& [first, level] : regions) summary.heights.push_back(level);
  return summary;
}

void TiledFlatRegions::Apply(FusedRasters* tile) const {
  if (options_.labels.empty()) return;
  const std::vector<int> id = LabelComponents(*tile, EdgesOf(tile->col0, tile->row0).first_component, nullptr);
  const int width = tile->dsm.width();
  for (std::size_t k = 0; k < id.size(); ++k) {
    if (id[k] < 0) continue;
    const float level = level_[static_cast<std::size_t>(Find(id[k]))];
    float& h = tile->dsm(static_cast<int>(k % width), static_cast<int>(k / width));
    if (std::isfinite(level) && std::isfinite(h)) h = level;
  }
}

}  // namespace satstereo
