#include "satstereo/mvs/fusion.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>

#include "satstereo/core/calendar.h"
#include "satstereo/core/check.h"
#include "satstereo/core/error.h"
#include "satstereo/core/loop_failure.h"
#include "satstereo/core/order_statistics.h"
#include "satstereo/mvs/dsm_registration.h"
#include "satstereo/mvs/height_uncertainty.h"
#include "satstereo/mvs/label_set.h"

namespace satstereo {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct Sample {
  float h;
  std::uint16_t pair;
  std::uint8_t label;
  std::uint8_t change_only;  // PointCloud::change_only
  float confidence;
  float intensity;  // the left image's, for ortho
};

// A total order on the samples, so that a cell's statistics do not depend on the order its points came in.
bool SampleLess(const Sample& a, const Sample& b) {
  if (a.h != b.h) return a.h < b.h;
  if (a.pair != b.pair) return a.pair < b.pair;
  if (a.label != b.label) return a.label < b.label;
  if (a.confidence != b.confidence) return a.confidence < b.confidence;
  if (a.intensity != b.intensity) return a.intensity < b.intensity;
  return a.change_only < b.change_only;
}

// An allocator whose resize leaves new trivial elements uninitialized: every sample of a window is
// written once where its cell's run starts, and zeroing them first cost 3 % of fusion.
template <typename T>
struct UninitializedAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = UninitializedAllocator<U>;
  };
  UninitializedAllocator() = default;
  template <typename U>
  UninitializedAllocator(const UninitializedAllocator<U>&) noexcept {}
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

// Every sample of a window, grouped by cell (compressed rows: cell k's samples are
// samples[offset[k], offset[k + 1])), each cell's sorted by SampleLess.
struct BinnedWindow {
  CellWindow window;
  std::vector<std::uint32_t> offset;
  std::vector<Sample, UninitializedAllocator<Sample>> samples;
};

MapBounds WindowBounds(const FusionGrid& grid, const CellWindow& w) {
  const double r = grid.resolution_m;
  return {grid.min_e + w.col0 * r, grid.max_n - (w.row0 + w.height) * r, grid.min_e + (w.col0 + w.width) * r,
          grid.max_n - w.row0 * r};
}

BinnedWindow Bin(const FusionGrid& grid, const CellWindow& window, const std::vector<CloudChunk>& chunks,
                 const std::map<std::uint16_t, PairShift>& shifts, double shift_margin_m) {
  MapBounds reach = WindowBounds(grid, window);
  reach.min_e -= shift_margin_m;
  reach.min_n -= shift_margin_m;
  reach.max_e += shift_margin_m;
  reach.max_n += shift_margin_m;
  const double r = grid.resolution_m;
  // Each chunk's hits in a vector of its own, reserved for all its points, then fitted, and freed once
  // placed: the peak is the window's samples twice and one chunk, where one vector grown by doubling
  // held up to three times as many.
  std::vector<std::vector<std::pair<std::uint32_t, Sample>>> hits;
  for (const CloudChunk& chunk : chunks) {
    if (!chunk.bounds.Intersects(reach)) continue;
    const std::shared_ptr<const PointCloud> cloud = chunk.cloud ? chunk.cloud : chunk.load();
    if (!cloud) continue;
    if (!cloud->empty() && !(cloud->crs == grid.crs)) {
      throw Error(ErrorCategory::kInvalidInput,
                  "fusion: a point cloud is in " + cloud->crs.Name() + ", the grid in " + grid.crs.Name());
    }
    std::vector<std::pair<std::uint32_t, Sample>> mine;
    mine.reserve(cloud->size());
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      double e = cloud->easting_m[i], n = cloud->northing_m[i], h = cloud->height_m[i];
      const std::uint16_t pair = cloud->pair_id[i];
      if (!shifts.empty()) {
        const auto s = shifts.find(pair);
        if (s != shifts.end() && s->second.applied) {
          e += s->second.dx_m;
          n += s->second.dy_m;
          h -= s->second.dz_m;
        }
      }
      const double fc = std::floor((e - grid.min_e) / r) - window.col0;
      const double fr = std::floor((grid.max_n - n) / r) - window.row0;
      if (!(fc >= 0 && fc < window.width && fr >= 0 && fr < window.height) || !std::isfinite(h)) continue;
      const auto cell = static_cast<std::uint32_t>(fr * window.width + fc);
      mine.push_back({cell, Sample{static_cast<float>(h), pair, cloud->label[i],
                                   cloud->change_only.empty() ? std::uint8_t{0} : cloud->change_only[i],
                                   cloud->confidence[i], cloud->intensity[i]}});
    }
    if (mine.empty()) continue;
    mine.shrink_to_fit();
    hits.push_back(std::move(mine));
  }
  BinnedWindow binned;
  binned.window = window;
  const std::size_t cells = static_cast<std::size_t>(window.width) * static_cast<std::size_t>(window.height);
  binned.offset.assign(cells + 1, 0);
  std::size_t total = 0;
  for (const auto& mine : hits) {
    total += mine.size();
    for (const auto& [cell, sample] : mine) ++binned.offset[cell + 1];
  }
  for (std::size_t k = 0; k < cells; ++k) binned.offset[k + 1] += binned.offset[k];
  binned.samples.resize(total);
  std::vector<std::uint32_t> next(binned.offset.begin(), binned.offset.end() - 1);
  for (auto& mine : hits) {
    for (const auto& [cell, sample] : mine) binned.samples[next[cell]++] = sample;
    std::vector<std::pair<std::uint32_t, Sample>>().swap(mine);  // freed as soon as placed
  }
  for (std::size_t k = 0; k < cells; ++k) {
    std::sort(binned.samples.begin() + binned.offset[k], binned.samples.begin() + binned.offset[k + 1], SampleLess);
  }
  return binned;
}

std::uint8_t VoteLabel(const Sample* s, std::size_t n) {
  struct Tally {
    std::uint8_t label;
    double weight;
    int count;
  };
  std::vector<Tally> tally;
  for (std::size_t i = 0; i < n; ++i) {
    auto it = std::find_if(tally.begin(), tally.end(), [&](const Tally& t) { return t.label == s[i].label; });
    if (it == tally.end()) {
      tally.push_back({s[i].label, 0.0, 0});
      it = tally.end() - 1;
    }
    it->weight += s[i].confidence;
    ++it->count;
  }
  const auto best = std::min_element(tally.begin(), tally.end(), [](const Tally& a, const Tally& b) {
    if (a.weight != b.weight) return a.weight > b.weight;
    if (a.count != b.count) return a.count > b.count;
    return a.label < b.label;
  });
  return best->label;
}

FusedRasters Allocate(const CellWindow& w) {
  FusedRasters out;
  out.col0 = w.col0;
  out.row0 = w.row0;
  out.dsm = Image<float>(w.width, w.height, kNaN);
  out.labels = Image<std::uint8_t>(w.width, w.height, kNoLabel);
  out.count = Image<std::uint16_t>(w.width, w.height, 0);
  out.pairs = Image<std::uint8_t>(w.width, w.height, 0);
  out.mad = Image<float>(w.width, w.height, kNaN);
  out.ortho = Image<float>(w.width, w.height, kNaN);
  out.filled = Image<std::uint8_t>(w.width, w.height, 0);
  out.bound68 = Image<float>(w.width, w.height, kNaN);
  out.bound90 = Image<float>(w.width, w.height, kNaN);
  out.change = Image<std::uint32_t>(w.width, w.height, 0);
  out.base_to_height = Image<float>(w.width, w.height, kNaN);
  return out;
}

// FusionOptions::min_neighbours: 1..8 turns the neighbour rasterization on.
bool FromNeighbours(const FusionOptions& options) { return options.min_neighbours >= 1 && options.min_neighbours <= 8; }
// Whether a cell's value may depend on its 8 neighbours' points (the tiles then need a 1-cell halo).
bool UsesNeighbourCells(const FusionOptions& options) { return FromNeighbours(options) || options.support_below > 0; }

// Calls visit(k) with the index k of each cell of the 3 x 3 neighbourhood of (col, row) inside the
// window, the centre itself only `with_centre`.
template <typename Visit>
void ForEachNeighbourCell(const CellWindow& w, int col, int row, bool with_centre, const Visit& visit) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int c = col + dx, r = row + dy;
      if ((dx == 0 && dy == 0 && !with_centre) || c < 0 || r < 0 || c >= w.width || r >= w.height) continue;
      visit(static_cast<std::size_t>(r) * w.width + c);
    }
  }
}

// FusionOptions::pair_agreement_m: keeps the heights of the pairs whose median lies within `tolerance`
// of another pair's median, when there are such pairs; the others stay as they are. `heights` and
// `pairs` run in parallel; their order is kept.
void KeepAgreeingPairs(double tolerance, std::vector<float>* heights, std::vector<std::uint16_t>* pairs,
                       std::vector<std::pair<std::uint16_t, float>>* scratch) {
  const std::size_t n = heights->size();
  scratch->clear();
  for (std::size_t i = 0; i < n; ++i) scratch->push_back({(*pairs)[i], (*heights)[i]});
  std::sort(scratch->begin(), scratch->end());
  // Each pair's median (the upper one), in pair order.
  std::vector<std::pair<std::uint16_t, float>> medians;
  for (std::size_t a = 0; a < scratch->size();) {
    std::size_t b = a;
    while (b < scratch->size() && (*scratch)[b].first == (*scratch)[a].first) ++b;
    medians.push_back({(*scratch)[a].first, (*scratch)[a + (b - a) / 2].second});
    a = b;
  }
  if (medians.size() < 2) return;
  std::vector<std::uint16_t> agreeing;
  for (std::size_t p = 0; p < medians.size(); ++p) {
    for (std::size_t q = 0; q < medians.size(); ++q) {
      if (p != q && std::abs(medians[p].second - medians[q].second) <= tolerance) {
        agreeing.push_back(medians[p].first);
        break;
      }
    }
  }
  if (agreeing.empty() || agreeing.size() == medians.size()) return;
  std::size_t out = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::binary_search(agreeing.begin(), agreeing.end(), (*pairs)[i])) continue;
    (*heights)[out] = (*heights)[i];
    (*pairs)[out] = (*pairs)[i];
    ++out;
  }
  heights->resize(out);
  pairs->resize(out);
}

// FusionOptions::change_policy: what a cell's samples say of a change between the dates.
struct CellChange {
  bool changed = false;
  std::vector<std::uint16_t> pairs;  // the chosen group's pairs, sorted
  double day = 0;                    // the first day of the latest group
};

// Each pair's median height in the cell (the upper one), the pairs in `medians` sorted by height,
// split at the widest gap that leaves change_min_pairs on both sides; a change when that gap is at
// least change_min_m and wider than either group, and every pair of one group is dated before every
// pair of the other.
void FindChange(const Sample* s, std::size_t n, const FusionPairs& pairs, const FusionOptions& options,
                std::vector<std::pair<std::uint16_t, float>>* scratch,
                std::vector<std::pair<float, std::uint16_t>>* medians, CellChange* change) {
  change->changed = false;
  // The samples come sorted by height: two groups change_min_m apart need that range.
  if (n < 2 || s[n - 1].h - s[0].h < options.change_min_m) return;
  const std::size_t min_pairs = static_cast<std::size_t>(options.change_min_pairs);
  scratch->clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(pairs.Day(s[i].pair))) scratch->push_back({s[i].pair, s[i].h});
  }
  if (scratch->size() < 2 * min_pairs) return;
  std::sort(scratch->begin(), scratch->end());
  medians->clear();
  for (std::size_t a = 0; a < scratch->size();) {
    std::size_t b = a;
    while (b < scratch->size() && (*scratch)[b].first == (*scratch)[a].first) ++b;
    medians->push_back({(*scratch)[a + (b - a) / 2].second, (*scratch)[a].first});
    a = b;
  }
  const std::size_t p = medians->size();
  if (p < 2 * min_pairs) return;
  std::sort(medians->begin(), medians->end());
  std::size_t split = 0;
  float gap = -1;
  for (std::size_t k = min_pairs; k + min_pairs <= p; ++k) {
    const float g = (*medians)[k].first - (*medians)[k - 1].first;
    if (g > gap) gap = g, split = k;
  }
  const float low_width = (*medians)[split - 1].first - (*medians)[0].first;
  const float high_width = (*medians)[p - 1].first - (*medians)[split].first;
  if (!(gap >= options.change_min_m && gap > low_width && gap > high_width)) return;
  double low_first = kUnbounded, low_last = -kUnbounded, high_first = kUnbounded, high_last = -kUnbounded;
  for (std::size_t k = 0; k < p; ++k) {
    const double day = pairs.Day((*medians)[k].second);
    double& first = k < split ? low_first : high_first;
    double& last = k < split ? low_last : high_last;
    first = std::min(first, day);
    last = std::max(last, day);
  }
  const bool low_earlier = low_last < high_first, high_earlier = high_last < low_first;
  if (!low_earlier && !high_earlier) return;
  // The latest group, or with kMode the larger one (ties: the latest).
  bool take_high = low_earlier;
  if (options.change_policy == ChangePolicy::kMode && split != p - split) take_high = p - split > split;
  change->changed = true;
  change->day = low_earlier ? high_first : low_first;
  change->pairs.clear();
  for (std::size_t k = take_high ? split : 0; k < (take_high ? p : split); ++k) {
    change->pairs.push_back((*medians)[k].second);
  }
  std::sort(change->pairs.begin(), change->pairs.end());
}

// The changes of a window: change k of cell i is changes[index[i]] (index -1: none).
struct WindowChanges {
  std::vector<std::int32_t> index;
  std::vector<CellChange> changes;
};

// Keeps the changes a square of change_min_side_cells changed cells covers (a morphological opening):
// a construction is a region; the lone cells and thin lines where a pair's heights split by date by
// chance are building edges and occlusions.
void OpenChanges(const CellWindow& w, int side, std::vector<std::int32_t>* index) {
  const int r = side / 2;
  if (r == 0) return;
  const auto changed = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w.width && y < w.height && (*index)[static_cast<std::size_t>(y) * w.width + x] >= 0;
  };
  // Erosion: the centres of full squares.
  std::vector<std::uint8_t> core(index->size(), 0);
  for (int y = 0; y < w.height; ++y) {
    for (int x = 0; x < w.width; ++x) {
      bool full = changed(x, y);
      for (int dy = -r; dy <= r && full; ++dy) {
        for (int dx = -r; dx <= r && full; ++dx) full = changed(x + dx, y + dy);
      }
      core[static_cast<std::size_t>(y) * w.width + x] = full;
    }
  }
  // Dilation of the centres, within the changed cells.
  for (int y = 0; y < w.height; ++y) {
    for (int x = 0; x < w.width; ++x) {
      std::int32_t& i = (*index)[static_cast<std::size_t>(y) * w.width + x];
      if (i < 0) continue;
      bool covered = false;
      for (int dy = -r; dy <= r && !covered; ++dy) {
        for (int dx = -r; dx <= r && !covered; ++dx) {
          const int xx = x + dx, yy = y + dy;
          covered = xx >= 0 && yy >= 0 && xx < w.width && yy < w.height &&
                    core[static_cast<std::size_t>(yy) * w.width + xx] != 0;
        }
      }
      if (!covered) i = -1;
    }
  }
}

// FusionOptions::change_policy over a window: each cell's own samples (FindChange), then OpenChanges.
WindowChanges FindWindowChanges(const BinnedWindow& binned, const FusionOptions& options, const FusionPairs& pairs) {
  const CellWindow& w = binned.window;
  WindowChanges out;
  out.index.assign(static_cast<std::size_t>(w.width) * w.height, -1);
  std::vector<std::pair<std::uint16_t, float>> scratch;
  std::vector<std::pair<float, std::uint16_t>> medians;
  CellChange change;
  const std::size_t min_points = static_cast<std::size_t>(std::max(1, options.min_points));
  for (std::size_t k = 0; k < out.index.size(); ++k) {
    const std::size_t n = binned.offset[k + 1] - binned.offset[k];
    if (n < min_points) continue;
    FindChange(binned.samples.data() + binned.offset[k], n, pairs, options, &scratch, &medians, &change);
    if (!change.changed) continue;
    out.index[k] = static_cast<std::int32_t>(out.changes.size());
    out.changes.push_back(change);
  }
  OpenChanges(w, options.change_min_side_cells, &out.index);
  return out;
}

// A window without a change.
WindowChanges NoChanges(const BinnedWindow& binned) {
  WindowChanges none;
  none.index.assign(binned.offset.size() - 1, -1);
  return none;
}

// Drops the change_only samples of the cells without a change: those cells see what a median fusion
// sees.
void DropChangeOnlySamples(const WindowChanges& changes, BinnedWindow* binned) {
  const bool flagged =
      std::any_of(binned->samples.begin(), binned->samples.end(), [](const Sample& s) { return s.change_only != 0; });
  if (!flagged) return;
  std::uint32_t write = 0;
  for (std::size_t k = 0; k + 1 < binned->offset.size(); ++k) {
    const std::uint32_t begin = binned->offset[k], end = binned->offset[k + 1];
    binned->offset[k] = write;
    for (std::uint32_t i = begin; i < end; ++i) {
      if (binned->samples[i].change_only && changes.index[k] < 0) continue;
      binned->samples[write++] = binned->samples[i];
    }
  }
  binned->offset.back() = write;
  binned->samples.resize(write);
}

// The median of a multiset given as (value, multiplicity), as MedianInPlace gives it (the mean of the two
// middle values of an even count).
float WeightedMedian(std::vector<std::pair<float, std::uint32_t>>* values) {
  // A cell has a few pairs: an insertion sort.
  std::vector<std::pair<float, std::uint32_t>>& sorted = *values;
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    for (std::size_t j = i; j > 0 && sorted[j] < sorted[j - 1]; --j) std::swap(sorted[j], sorted[j - 1]);
  }
  std::uint64_t n = 0;
  for (const auto& [v, count] : *values) n += count;
  const auto at = [&](std::uint64_t k) {  // the k-th smallest, from 0
    for (const auto& [v, count] : *values) {
      if (k < count) return v;
      k -= count;
    }
    return values->back().first;
  };
  if (n % 2) return at(n / 2);
  return static_cast<float>(0.5 * (static_cast<double>(at(n / 2 - 1)) + at(n / 2)));
}

// YYYYMMDD of a UTC DaysSinceEpoch value.
std::uint32_t YearMonthDay(double days) {
  const std::string iso = IsoDateTimeOfDays(days);  // "YYYY-MM-DDThh:mm:ssZ"
  return static_cast<std::uint32_t>(std::stoul(iso.substr(0, 4)) * 10000 + std::stoul(iso.substr(5, 2)) * 100 +
                                    std::stoul(iso.substr(8, 2)));
}

// Per-cell statistics of the binned samples; with `only_pair`, of that pair's samples alone (heights only).
// With `changes` (FindWindowChanges), the changed cells from their chosen group's samples.
FusedRasters Reduce(const BinnedWindow& binned, const FusionOptions& options, const FusionPairs& pairs = {},
                    const WindowChanges* changes = nullptr, std::optional<std::uint16_t> only_pair = std::nullopt) {
  const CellWindow& w = binned.window;
  FusedRasters out = Allocate(w);
  const LabelSet canopy_labels(options.canopy_labels);
  std::vector<Sample> subset, gathered;
  std::vector<float> heights, deviation, intensities;
  std::vector<std::pair<float, std::uint32_t>> geometry;  // (base-to-height ratio, points)
  std::vector<float> base_to_height;                      // by pair id
  for (std::size_t p = 0; p < pairs.intersection_deg.size(); ++p) {
    base_to_height.push_back(static_cast<float>(pairs.BaseToHeight(static_cast<std::uint16_t>(p))));
  }
  std::vector<std::uint16_t> pair_ids, height_pairs;
  std::vector<std::pair<std::uint16_t, float>> agreement_scratch;
  const bool agreement = options.pair_agreement_m > 0 && !only_pair;
  for (int row = 0; row < w.height; ++row) {
    for (int col = 0; col < w.width; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * w.width + col;
      const Sample* s = binned.samples.data() + binned.offset[k];
      std::size_t n = binned.offset[k + 1] - binned.offset[k];
      if (only_pair) {
        subset.clear();
        for (std::size_t i = 0; i < n; ++i) {
          if (s[i].pair == *only_pair) subset.push_back(s[i]);
        }
        s = subset.data();
        n = subset.size();
      }
      bool own = true;
      if (n == 0 && !only_pair && FromNeighbours(options)) {
        // No point of its own: the points of its neighbour cells (FusionOptions::min_neighbours).
        gathered.clear();
        int neighbours = 0;
        ForEachNeighbourCell(w, col, row, false, [&](std::size_t kk) {
          if (binned.offset[kk + 1] == binned.offset[kk]) return;
          ++neighbours;
          gathered.insert(gathered.end(), binned.samples.begin() + binned.offset[kk],
                          binned.samples.begin() + binned.offset[kk + 1]);
        });
        if (neighbours < options.min_neighbours) continue;
        std::sort(gathered.begin(), gathered.end(), SampleLess);
        s = gathered.data();
        n = gathered.size();
        own = false;
      }
      if (n == 0 || n < static_cast<std::size_t>(options.min_points)) continue;
      // A change between the dates: the cell is fused from the chosen group's samples alone.
      bool changed = false;
      if (changes != nullptr && own && changes->index[k] >= 0) {
        const CellChange& change = changes->changes[static_cast<std::size_t>(changes->index[k])];
        {
          changed = true;
          subset.clear();
          for (std::size_t i = 0; i < n; ++i) {
            if (std::binary_search(change.pairs.begin(), change.pairs.end(), s[i].pair)) subset.push_back(s[i]);
          }
          s = subset.data();
          n = subset.size();
          out.change(col, row) = YearMonthDay(change.day);
        }
      }
      // The height's samples: the cell's own, or with fewer than support_below of them, those of its
      // 3 x 3 neighbourhood (FusionOptions::support_below). Labels and pairs stay the cell's own.
      const bool supported = own && !only_pair && !changed && static_cast<std::int64_t>(n) < options.support_below;
      std::uint8_t label = kNoLabel;
      if (!only_pair) {
        label = options.label_fusion == LabelFusion::kMedianSample ? s[(n - 1) / 2].label : VoteLabel(s, n);
      }
      // FusionOptions::height_from_label: only the samples of the cell's label (it has at least one).
      const bool by_label = options.height_from_label && !only_pair && label != kNoLabel;
      heights.clear();
      height_pairs.clear();
      if (supported) {
        ForEachNeighbourCell(w, col, row, true, [&](std::size_t kk) {
          for (std::size_t i = binned.offset[kk]; i < binned.offset[kk + 1]; ++i) {
            if (!by_label || binned.samples[i].label == label) {
              heights.push_back(binned.samples[i].h);
              if (agreement) height_pairs.push_back(binned.samples[i].pair);
            }
          }
        });
      } else {
        for (std::size_t i = 0; i < n; ++i) {
          if (!by_label || s[i].label == label) {
            heights.push_back(s[i].h);
            if (agreement) height_pairs.push_back(s[i].pair);
          }
        }
      }
      if (agreement) KeepAgreeingPairs(options.pair_agreement_m, &heights, &height_pairs, &agreement_scratch);
      const bool canopy = by_label && canopy_labels.Contains(label);
      // A cell's own samples (or its neighbours', gathered) come sorted by height (SampleLess), and so
      // do those of its label: their median and deviation need no selection.
      const bool sorted = !supported && !canopy;
      const double height = canopy   ? QuantileInPlace(&heights, options.canopy_quantile)
                            : sorted ? MedianOfSorted(heights)
                                     : MedianInPlace(&heights);
      out.dsm(col, row) = static_cast<float>(height);
      if (own) out.count(col, row) = static_cast<std::uint16_t>(std::min<std::size_t>(n, 65535));
      if (only_pair) continue;
      out.labels(col, row) = label;
      deviation.clear();
      pair_ids.clear();
      for (std::size_t i = 0; i < n; ++i) pair_ids.push_back(s[i].pair);
      if (sorted) {
        out.mad(col, row) = static_cast<float>(MedianDeviationOfSorted(heights, height));
      } else {
        for (const float h : heights) deviation.push_back(static_cast<float>(std::abs(h - height)));
        out.mad(col, row) = static_cast<float>(MedianInPlace(&deviation));
      }
      intensities.clear();
      for (std::size_t i = 0; i < n; ++i) intensities.push_back(s[i].intensity);
      out.ortho(col, row) = static_cast<float>(MedianInPlace(&intensities));
      std::sort(pair_ids.begin(), pair_ids.end());
      // The median base-to-height ratio of the points: a few pairs' values, each as often as its points.
      geometry.clear();
      for (std::size_t a = 0; a < pair_ids.size();) {
        std::size_t b = a;
        while (b < pair_ids.size() && pair_ids[b] == pair_ids[a]) ++b;
        const float bh = pair_ids[a] < base_to_height.size() ? base_to_height[pair_ids[a]] : kNaN;
        if (std::isfinite(bh)) geometry.push_back({bh, static_cast<std::uint32_t>(b - a)});
        a = b;
      }
      if (!geometry.empty()) out.base_to_height(col, row) = WeightedMedian(&geometry);
      const auto distinct = std::unique(pair_ids.begin(), pair_ids.end()) - pair_ids.begin();
      out.pairs(col, row) = static_cast<std::uint8_t>(std::min<std::ptrdiff_t>(distinct, 255));
    }
  }
  return out;
}

// See FusionOptions::fill_holes.
void FillHoles(FusedRasters* r, int max_cells) {
  // The 4 grid lines through a cell, each as its two opposite directions.
  static constexpr int kLines[4][2][2] = {{{1, 0}, {-1, 0}}, {{0, 1}, {0, -1}}, {{1, 1}, {-1, -1}}, {{1, -1}, {-1, 1}}};
  // Two lines: a hole, a gap between two buildings or a bay of the data qualifies; a cell beside a
  // straight edge or outside a corner of the data has valid cells on one side of every line.
  static constexpr int kMinEnclosingLines = 2;
  const int width = r->dsm.width(), height = r->dsm.height();
  const Image<float> source = r->dsm.Clone();
  const Image<std::uint8_t> source_labels = r->labels.Clone();
  // The first valid cell from (x, y) in direction d within max_cells, or false.
  auto first_valid = [&](int x, int y, const int(&d)[2], int* fx, int* fy) {
    for (int step = 1; step <= max_cells; ++step) {
      const int xx = x + d[0] * step, yy = y + d[1] * step;
      if (xx < 0 || yy < 0 || xx >= width || yy >= height) return false;
      if (!std::isnan(source(xx, yy))) {
        *fx = xx;
        *fy = yy;
        return true;
      }
    }
    return false;
  };
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (!std::isnan(source(x, y))) continue;
      // The lowest of the valid cells found in the 8 directions, and that cell's label.
      int enclosed = 0;
      float lowest = std::numeric_limits<float>::infinity();
      std::uint8_t label = kNoLabel;
      for (const auto& line : kLines) {
        int found = 0;
        for (const auto& direction : line) {
          int fx = 0, fy = 0;
          if (!first_valid(x, y, direction, &fx, &fy)) continue;
          ++found;
          if (source(fx, fy) < lowest) {
            lowest = source(fx, fy);
            label = source_labels(fx, fy);
          }
        }
        enclosed += found == 2;
      }
      if (enclosed >= kMinEnclosingLines) {
        r->dsm(x, y) = lowest;
        r->labels(x, y) = label;
        r->filled(x, y) = 1;
      }
    }
  }
}

template <typename T>
void CopyInto(const Image<T>& from, int x0, int y0, int width, int height, Image<T>* to) {
  Image<T> out(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) out(x, y) = from(x0 + x, y0 + y);
  }
  *to = std::move(out);
}

// FusionOptions::ground_labels: the terrain is estimated on square blocks of cells aligned on the grid
// (so that it does not depend on the tiling), each block's value the lower quartile of its cells'
// ground medians (fattened points are a minority of a block's ground, and all above it), the terrain
// the median of the block values within kTerrainBlocks blocks (robust to a block under a building).
constexpr int kTerrainBlocks = 4;
int TerrainBlockCells(const FusionGrid& grid, const FusionOptions& options) {
  return std::max(
      1, static_cast<int>(std::lround(options.ground_window_m / grid.resolution_m / (2 * kTerrainBlocks + 1))));
}
// The halo in cells a window needs around the cells whose samples it filters.
int GroundFilterHalo(const FusionGrid& grid, const FusionOptions& options) {
  if (options.ground_labels.empty()) return 0;
  return (kTerrainBlocks + 1) * TerrainBlockCells(grid, options);
}

// Drops the ground samples above the terrain (FusionOptions::ground_labels) from `binned`; returns
// how many of them were in `core`.
std::int64_t FilterGround(const FusionGrid& grid, const FusionOptions& options, const CellWindow& core,
                          BinnedWindow* binned) {
  if (options.ground_labels.empty()) return 0;
  const CellWindow& w = binned->window;
  const LabelSet ground_labels(options.ground_labels);
  const int b = TerrainBlockCells(grid, options);
  // Blocks covering the window, in global block coordinates.
  const int bc0 = w.col0 / b, br0 = w.row0 / b;
  const int bc1 = (w.col0 + w.width - 1) / b, br1 = (w.row0 + w.height - 1) / b;
  const int bw = bc1 - bc0 + 1, bh = br1 - br0 + 1;
  std::vector<std::vector<float>> cell_medians(static_cast<std::size_t>(bw) * bh);
  std::vector<float> ground;
  for (int row = 0; row < w.height; ++row) {
    for (int col = 0; col < w.width; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * w.width + col;
      ground.clear();
      for (std::size_t i = binned->offset[k]; i < binned->offset[k + 1]; ++i) {
        if (ground_labels.Contains(binned->samples[i].label)) ground.push_back(binned->samples[i].h);
      }
      if (ground.empty()) continue;
      const int bx = (w.col0 + col) / b - bc0, by = (w.row0 + row) / b - br0;
      cell_medians[static_cast<std::size_t>(by) * bw + bx].push_back(static_cast<float>(MedianInPlace(&ground)));
    }
  }
  // A block's value needs a quarter of its cells with ground points.
  const std::size_t min_cells = std::max<std::size_t>(1, static_cast<std::size_t>(b) * b / 4);
  std::vector<float> block_value(cell_medians.size(), kNaN);
  for (std::size_t i = 0; i < cell_medians.size(); ++i) {
    std::vector<float>& v = cell_medians[i];
    if (v.size() < min_cells) continue;
    const auto q = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 4);
    std::nth_element(v.begin(), q, v.end());
    block_value[i] = *q;
  }
  std::vector<float> terrain(block_value.size(), kNaN), around;
  for (int by = 0; by < bh; ++by) {
    for (int bx = 0; bx < bw; ++bx) {
      around.clear();
      for (int y = std::max(0, by - kTerrainBlocks); y <= std::min(bh - 1, by + kTerrainBlocks); ++y) {
        for (int x = std::max(0, bx - kTerrainBlocks); x <= std::min(bw - 1, bx + kTerrainBlocks); ++x) {
          const float v = block_value[static_cast<std::size_t>(y) * bw + x];
          if (std::isfinite(v)) around.push_back(v);
        }
      }
      // At least a fifth of the neighbourhood's blocks.
      if (around.size() * 5 < static_cast<std::size_t>((2 * kTerrainBlocks + 1) * (2 * kTerrainBlocks + 1))) continue;
      terrain[static_cast<std::size_t>(by) * bw + bx] = static_cast<float>(MedianInPlace(&around));
    }
  }
  // Compact the samples in place.
  std::int64_t dropped = 0;
  std::uint32_t write = 0;
  for (int row = 0; row < w.height; ++row) {
    for (int col = 0; col < w.width; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * w.width + col;
      const int bx = (w.col0 + col) / b - bc0, by = (w.row0 + row) / b - br0;
      const float limit =
          terrain[static_cast<std::size_t>(by) * bw + bx] + static_cast<float>(options.ground_max_above_m);
      const bool in_core = w.col0 + col >= core.col0 && w.col0 + col < core.col0 + core.width &&
                           w.row0 + row >= core.row0 && w.row0 + row < core.row0 + core.height;
      const std::uint32_t begin = binned->offset[k], end = binned->offset[k + 1];
      binned->offset[k] = write;
      for (std::uint32_t i = begin; i < end; ++i) {
        const Sample& sample = binned->samples[i];
        if (ground_labels.Contains(sample.label) && sample.h > limit) {  // false where the terrain is NaN
          if (in_core) ++dropped;
          continue;
        }
        binned->samples[write++] = sample;
      }
    }
  }
  binned->offset.back() = write;
  binned->samples.resize(write);
  return dropped;
}

// The fused tile `tile`, computed over `tile` plus a halo for the neighbour cells and hole filling,
// then cropped to it.
// The halo of cells a tile is computed with.
int TileHalo(const FusionGrid& grid, const FusionOptions& options) {
  // The opening of the changes reads up to twice its radius away.
  const int change_halo = options.change_policy != ChangePolicy::kMedian ? 2 * (options.change_min_side_cells / 2) : 0;
  // The bounds read each cell's 8 neighbours (CellRelief), as the neighbour tile makes them: one cell more.
  const int bounds_halo = 1;
  const int used_halo = (options.fill_holes ? options.max_hole_cells : 0) + (UsesNeighbourCells(options) ? 1 : 0) +
                        change_halo + bounds_halo;
  return used_halo + GroundFilterHalo(grid, options);
}

CellWindow WidenedTile(const FusionGrid& grid, const CellWindow& tile, int halo) {
  CellWindow wide;
  wide.col0 = std::max(0, tile.col0 - halo);
  wide.row0 = std::max(0, tile.row0 - halo);
  wide.width = std::min(grid.width, tile.col0 + tile.width + halo) - wide.col0;
  wide.height = std::min(grid.height, tile.row0 + tile.height + halo) - wide.row0;
  return wide;
}

double ShiftMargin(const FusionGrid& grid, const FusionOptions& options) {
  return options.co_register ? options.max_shift_m + grid.resolution_m : 0.0;
}

FusedRasters FuseWindow(const FusionGrid& grid, const CellWindow& tile, const std::vector<CloudChunk>& chunks,
                        const std::map<std::uint16_t, PairShift>& shifts, const FusionPairs& pairs,
                        const FusionOptions& options, std::int64_t* points, std::int64_t* ground_dropped,
                        std::int64_t* over_uncertainty) {
  const int halo = TileHalo(grid, options);
  const CellWindow wide = WidenedTile(grid, tile, halo);
  BinnedWindow binned = Bin(grid, wide, chunks, shifts, ShiftMargin(grid, options));
  *ground_dropped += FilterGround(grid, options, tile, &binned);
  std::optional<WindowChanges> changes;
  if (options.change_policy != ChangePolicy::kMedian && !pairs.days.empty()) {
    changes = FindWindowChanges(binned, options, pairs);
    DropChangeOnlySamples(*changes, &binned);
  } else {
    DropChangeOnlySamples(NoChanges(binned), &binned);
  }
  FusedRasters r = Reduce(binned, options, pairs, changes ? &*changes : nullptr);
  if (options.fill_holes) FillHoles(&r, options.max_hole_cells);
  // The tile's cells, whose relief reads their neighbours in the halo.
  const int dx = tile.col0 - wide.col0, dy = tile.row0 - wide.row0;
  AddHeightBounds(HeightUncertaintyModel::Fitted(), grid.resolution_m, &r, {dx, dy, tile.width, tile.height});
  FusedRasters out;
  out.col0 = tile.col0;
  out.row0 = tile.row0;
  CopyInto(r.dsm, dx, dy, tile.width, tile.height, &out.dsm);
  CopyInto(r.labels, dx, dy, tile.width, tile.height, &out.labels);
  CopyInto(r.count, dx, dy, tile.width, tile.height, &out.count);
  CopyInto(r.pairs, dx, dy, tile.width, tile.height, &out.pairs);
  CopyInto(r.mad, dx, dy, tile.width, tile.height, &out.mad);
  CopyInto(r.ortho, dx, dy, tile.width, tile.height, &out.ortho);
  CopyInto(r.filled, dx, dy, tile.width, tile.height, &out.filled);
  CopyInto(r.change, dx, dy, tile.width, tile.height, &out.change);
  CopyInto(r.bound68, dx, dy, tile.width, tile.height, &out.bound68);
  CopyInto(r.bound90, dx, dy, tile.width, tile.height, &out.bound90);
  CopyInto(r.base_to_height, dx, dy, tile.width, tile.height, &out.base_to_height);
  for (int y = 0; y < tile.height; ++y) {
    for (int x = 0; x < tile.width; ++x) *points += out.count(x, y);
  }
  if (options.max_uncertainty_m > 0) {
    // The bounds stay: they say why the cell was emptied.
    for (int y = 0; y < tile.height; ++y) {
      for (int x = 0; x < tile.width; ++x) {
        if (std::isnan(out.dsm(x, y)) || out.bound68(x, y) < options.max_uncertainty_m) continue;
        out.dsm(x, y) = kNaN;
        out.filled(x, y) = 0;
        ++*over_uncertainty;
      }
    }
  }
  return out;
}

// Each pair's shift to the all-pairs median over the central registration window.
std::vector<PairShift> RegisterPairs(const FusionGrid& grid, const std::vector<CloudChunk>& chunks,
                                     const FusionOptions& options) {
  CellWindow w;
  w.width = std::min(grid.width, options.registration_window_cells);
  w.height = std::min(grid.height, options.registration_window_cells);
  w.col0 = (grid.width - w.width) / 2;
  w.row0 = (grid.height - w.height) / 2;
  BinnedWindow binned = Bin(grid, w, chunks, {}, 0.0);
  DropChangeOnlySamples(NoChanges(binned), &binned);  // the registration sees what a median fusion sees
  FusionOptions all = options;
  all.min_points = 1;
  const FusedRasters reference = Reduce(binned, all);
  std::vector<std::uint16_t> pair_ids;
  for (const Sample& s : binned.samples) pair_ids.push_back(s.pair);
  std::sort(pair_ids.begin(), pair_ids.end());
  pair_ids.erase(std::unique(pair_ids.begin(), pair_ids.end()), pair_ids.end());
  std::vector<PairShift> shifts;
  for (const std::uint16_t id : pair_ids) {
    const FusedRasters own = Reduce(binned, all, {}, nullptr, id);
    PairShift s;
    s.pair_id = id;
    for (int y = 0; y < w.height; ++y) {
      for (int x = 0; x < w.width; ++x) s.cells += std::isfinite(own.dsm(x, y)) && std::isfinite(reference.dsm(x, y));
    }
    // Fewer cells than a 16 x 16 patch do not determine a shift.
    if (s.cells >= 256) {
      const DsmRegistration reg = RegisterDsm(own.dsm.view(), reference.dsm.view(),
                                              {grid.resolution_m, grid.resolution_m}, options.max_shift_m);
      s.dx_m = reg.dx_m;
      s.dy_m = reg.dy_m;
      s.dz_m = reg.dz_m;
      s.applied = reg.applied;
    }
    shifts.push_back(s);
  }
  return shifts;
}

}  // namespace

std::array<double, 6> FusionGrid::Geotransform() const { return {min_e, resolution_m, 0.0, max_n, 0.0, -resolution_m}; }

std::string FusionGrid::Crs() const { return "EPSG:" + std::to_string(crs.Epsg()); }

MapBounds FusionGrid::Bounds() const {
  return {min_e, max_n - height * resolution_m, min_e + width * resolution_m, max_n};
}

FusionGrid MakeFusionGrid(const ProjectedCrs& crs, const MapBounds& box, double resolution_m) {
  if (!(resolution_m > 0) || !std::isfinite(resolution_m)) {
    throw Error(ErrorCategory::kInvalidInput,
                "fusion grid: resolution must be > 0, got " + std::to_string(resolution_m));
  }
  if (box.empty() || !std::isfinite(box.min_e + box.max_e + box.min_n + box.max_n)) {
    throw Error(ErrorCategory::kInvalidInput, "fusion grid: the area is empty");
  }
  FusionGrid g;
  g.crs = crs;
  g.resolution_m = resolution_m;
  g.min_e = std::floor(box.min_e / resolution_m) * resolution_m;
  g.max_n = std::ceil(box.max_n / resolution_m) * resolution_m;
  const double max_e = std::ceil(box.max_e / resolution_m) * resolution_m;
  const double min_n = std::floor(box.min_n / resolution_m) * resolution_m;
  const double cols = std::max(1.0, std::round((max_e - g.min_e) / resolution_m));
  const double rows = std::max(1.0, std::round((g.max_n - min_n) / resolution_m));
  if (cols * rows > 2147483648.0 || cols > 1e6 || rows > 1e6) {
    char text[160];
    std::snprintf(text, sizeof(text), "fusion grid: %.4g x %.4g cells at %.4g m is too large", cols, rows,
                  resolution_m);
    throw Error(ErrorCategory::kOutOfMemoryBudget, text);
  }
  g.width = static_cast<int>(cols);
  g.height = static_cast<int>(rows);
  return g;
}

bool FusionOptions::Check(std::string* why) const {
  if (!(ground_max_above_m < 1e4)) return CheckFailed(why, "ground_max_above_m must be below 1e4");
  return CheckFieldRanges(*this, why);
}

FusionOptions FusionOptions::Semantic() {
  FusionOptions f;
  f.label_fusion = LabelFusion::kWeightedVote;
  f.support_below = 6;
  f.max_hole_cells = 40;
  f.ground_labels = {2};
  f.height_from_label = true;
  f.canopy_labels = {5};
  return f;
}

double FusionPairs::Day(std::uint16_t pair) const {
  return pair < days.size() ? days[pair] : std::numeric_limits<double>::quiet_NaN();
}

double FusionPairs::BaseToHeight(std::uint16_t pair) const {
  if (pair >= intersection_deg.size()) return std::numeric_limits<double>::quiet_NaN();
  return 2 * std::tan(intersection_deg[pair] * std::numbers::pi / 360);
}

CloudChunk InMemoryChunk(std::shared_ptr<const PointCloud> cloud) {
  CloudChunk chunk;
  chunk.bounds = BoundsOf(*cloud);
  chunk.cloud = std::move(cloud);
  return chunk;
}

std::vector<CellWindow> FusionTiles(const FusionGrid& grid, const FusionOptions& options) {
  const int n = std::max(1, options.tile_cells);
  const int tiles_x = (grid.width + n - 1) / n;
  const int tiles_y = (grid.height + n - 1) / n;
  std::vector<CellWindow> tiles;
  tiles.reserve(static_cast<std::size_t>(tiles_x) * tiles_y);
  for (int t = 0; t < tiles_x * tiles_y; ++t) {
    CellWindow tile;
    tile.col0 = (t % tiles_x) * n;
    tile.row0 = (t / tiles_x) * n;
    tile.width = std::min(n, grid.width - tile.col0);
    tile.height = std::min(n, grid.height - tile.row0);
    tiles.push_back(tile);
  }
  return tiles;
}

MapBounds FusionTileReach(const FusionGrid& grid, const CellWindow& tile, const FusionOptions& options) {
  MapBounds reach = WindowBounds(grid, WidenedTile(grid, tile, TileHalo(grid, options)));
  const double margin = ShiftMargin(grid, options);
  reach.min_e -= margin;
  reach.min_n -= margin;
  reach.max_e += margin;
  reach.max_n += margin;
  return reach;
}

std::vector<PairShift> RegisterPairShifts(const FusionGrid& grid, const std::vector<CloudChunk>& chunks,
                                          const FusionOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "fusion options: " + why);
  if (!options.co_register) return {};
  return RegisterPairs(grid, chunks, options);
}

FusedRasters FuseTile(const FusionGrid& grid, const CellWindow& tile, const std::vector<CloudChunk>& chunks,
                      const std::vector<PairShift>& shifts, const FusionPairs& pairs, const FusionOptions& options,
                      FusedTileCounts* counts) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "fusion options: " + why);
  for (const CloudChunk& c : chunks) {
    if (!c.cloud && !c.load) throw Error(ErrorCategory::kInvalidInput, "fusion: a chunk has neither points nor loader");
  }
  std::map<std::uint16_t, PairShift> by_pair;
  for (const PairShift& s : shifts) by_pair[s.pair_id] = s;
  FusedTileCounts c;
  FusedRasters fused = FuseWindow(grid, tile, chunks, by_pair, pairs, options, &c.points_in, &c.ground_points_dropped,
                                  &c.cells_over_uncertainty);
  for (int y = 0; y < tile.height; ++y) {
    for (int x = 0; x < tile.width; ++x) {
      const bool v = std::isfinite(fused.dsm(x, y));
      c.cells_changed += fused.change(x, y) != 0;
      c.cells_valid += v;
      c.cells_filled += fused.filled(x, y);
      c.cells_from_neighbours += v && fused.count(x, y) == 0 && !fused.filled(x, y);
    }
  }
  if (counts) *counts = c;
  return fused;
}

FusionSummary FuseClouds(const FusionGrid& grid, const std::vector<CloudChunk>& chunks, const FusionOptions& options,
                         const FusedTileSink& sink, const Progress& progress, const FusionPairs& pairs) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "fusion options: " + why);
  for (const CloudChunk& c : chunks) {
    if (!c.cloud && !c.load) throw Error(ErrorCategory::kInvalidInput, "fusion: a chunk has neither points nor loader");
  }
  FusionSummary summary;
  summary.cells_total = static_cast<std::int64_t>(grid.width) * grid.height;
  summary.shifts = RegisterPairShifts(grid, chunks, options);
  const std::vector<CellWindow> tiles = FusionTiles(grid, options);
  const int n = static_cast<int>(tiles.size());
  summary.tiles = n;
  // The sink and the progress callback run one at a time, under a mutex (not an OpenMP critical
  // section: what they throw must reach LoopFailure).
  std::mutex sink_mutex;
  LoopFailure failure;
  int done = 0;
#pragma omp parallel for schedule(dynamic, 1)
  for (int t = 0; t < n; ++t) {
    failure.Run([&] {
      FusedTileCounts counts;
      const FusedRasters fused =
          FuseTile(grid, tiles[static_cast<std::size_t>(t)], chunks, summary.shifts, pairs, options, &counts);
      std::lock_guard<std::mutex> lock(sink_mutex);
      if (failure.failed()) return;
      summary.points_in += counts.points_in;
      summary.cells_valid += counts.cells_valid;
      summary.cells_filled += counts.cells_filled;
      summary.cells_from_neighbours += counts.cells_from_neighbours;
      summary.ground_points_dropped += counts.ground_points_dropped;
      summary.cells_changed += counts.cells_changed;
      summary.cells_over_uncertainty += counts.cells_over_uncertainty;
      if (sink) sink(fused);
      ++done;
      progress.Report(static_cast<double>(done) / n, "fusion");
    });
  }
  failure.Rethrow();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

FusedRasters FuseInMemory(const FusionGrid& grid, const std::vector<CloudChunk>& chunks, const FusionOptions& options,
                          FusionSummary* summary, const Progress& progress, const FusionPairs& pairs) {
  FusedRasters all = Allocate({0, 0, grid.width, grid.height});
  const auto paste = [&](const FusedRasters& tile) {
    const auto copy = [&](const auto& from, auto& to) {
      for (int y = 0; y < from.height(); ++y) {
        for (int x = 0; x < from.width(); ++x) to(tile.col0 + x, tile.row0 + y) = from(x, y);
      }
    };
    copy(tile.dsm, all.dsm);
    copy(tile.labels, all.labels);
    copy(tile.count, all.count);
    copy(tile.pairs, all.pairs);
    copy(tile.mad, all.mad);
    copy(tile.ortho, all.ortho);
    copy(tile.filled, all.filled);
    copy(tile.bound68, all.bound68);
    copy(tile.bound90, all.bound90);
    copy(tile.change, all.change);
    copy(tile.base_to_height, all.base_to_height);
  };
  const FusionSummary s = FuseClouds(grid, chunks, options, paste, progress, pairs);
  if (summary) *summary = s;
  return all;
}

}  // namespace satstereo
