#include "satstereo/mvs/fusion_files.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "satstereo/core/label_codes.h"
#include "satstereo/core/version.h"
#include "satstereo/draw/label_colors.h"
#include "satstereo/geo/crs.h"
#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/las_writer.h"
#include "satstereo/io/ply_writer.h"

namespace satstereo {

namespace {
constexpr std::uint8_t kFilledNoHeight = 255;  // filled.tif where the DSM has no height
}  // namespace

struct FusedRasterFiles::Impl {
  std::optional<GeoTiffStream> dsm, spread, ortho, labels, count, filled;
  Image<std::uint16_t> pairs;  // the pair counts as UInt16, kept from tile to tile
  Image<std::uint8_t> flags;   // filled.tif's values
};

FusedRasterFiles::FusedRasterFiles(const std::string& out_dir, const FusionGrid& grid, const FusionFileOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const std::filesystem::path dir(out_dir);
  GeoReference geo;
  geo.geotransform = grid.Geotransform();
  geo.crs = options.vertical.Crs(grid.crs);
  // Each band says what it holds and in which unit; every file has a nodata value.
  GeoTiffOptions heights;
  heights.nodata = std::numeric_limits<double>::quiet_NaN();
  heights.bands = {{options.vertical.HeightDescription() + " (median of the points in the cell)", "m"}};
  GeoReference horizontal = geo;  // the other rasters hold no heights
  horizontal.crs = grid.Crs();
  GeoTiffOptions spread = heights;
  spread.bands = {{"median absolute deviation of the heights of the points in the cell", "m"}};
  const int w = grid.width, h = grid.height;
  impl_->dsm.emplace((dir / "dsm.tif").string(), w, h, 1, PixelType::kFloat32, geo, heights);
  impl_->spread.emplace((dir / "spread.tif").string(), w, h, 1, PixelType::kFloat32, horizontal, spread);
  GeoTiffOptions ortho = heights;
  ortho.bands = {{"intensity: median of the points' left-image values in the cell", "DN"}};
  impl_->ortho.emplace((dir / "ortho.tif").string(), w, h, 1, PixelType::kFloat32, horizontal, ortho);
  if (options.labels) {
    GeoTiffOptions labels;
    labels.nodata = kLabelNoData;
    labels.color_table = LabelColorTable();
    labels.category_names = LabelCategoryNames();
    labels.bands = {{"label: US3D / ASPRS class code (vote of the points in the cell)", ""}};
    impl_->labels.emplace((dir / "labels.tif").string(), w, h, 1, PixelType::kUInt8, horizontal, labels);
  }
  GeoTiffOptions count;
  count.nodata = 0;  // no point in the cell
  count.bands = {{"points in the cell", "points"}, {"distinct pairs among the points in the cell", "pairs"}};
  impl_->count.emplace((dir / "count.tif").string(), w, h, 2, PixelType::kUInt16, horizontal, count);
  if (options.filled) {
    GeoTiffOptions filled;
    filled.nodata = kFilledNoHeight;
    filled.bands = {{"1: height set by hole filling, 0: measured, 255: no height", ""}};
    impl_->filled.emplace((dir / "filled.tif").string(), w, h, 1, PixelType::kUInt8, horizontal, filled);
  }
}

FusedRasterFiles::~FusedRasterFiles() = default;

void FusedRasterFiles::Write(const FusedRasters& r) {
  Impl& m = *impl_;
  m.dsm->Write<float>(1, r.col0, r.row0, r.dsm.view());
  m.spread->Write<float>(1, r.col0, r.row0, r.mad.view());
  m.ortho->Write<float>(1, r.col0, r.row0, r.ortho.view());
  if (m.labels) m.labels->Write<std::uint8_t>(1, r.col0, r.row0, r.labels.view());
  Image<std::uint16_t>& pairs = m.pairs;
  if (pairs.width() != r.pairs.width() || pairs.height() != r.pairs.height()) {
    pairs.Reset(r.pairs.width(), r.pairs.height());
  }
  for (int y = 0; y < pairs.height(); ++y) {
    for (int x = 0; x < pairs.width(); ++x) pairs(x, y) = r.pairs(x, y);
  }
  m.count->Write<std::uint16_t>(1, r.col0, r.row0, r.count.view());
  m.count->Write<std::uint16_t>(2, r.col0, r.row0, pairs.view());
  if (m.filled) {
    Image<std::uint8_t>& flags = m.flags;
    if (flags.width() != r.filled.width() || flags.height() != r.filled.height()) {
      flags.Reset(r.filled.width(), r.filled.height());
    }
    for (int y = 0; y < flags.height(); ++y) {
      for (int x = 0; x < flags.width(); ++x) flags(x, y) = std::isnan(r.dsm(x, y)) ? kFilledNoHeight : r.filled(x, y);
    }
    m.filled->Write<std::uint8_t>(1, r.col0, r.row0, flags.view());
  }
}

void FusedRasterFiles::Commit() {
  for (const std::function<void()>& commit : CommitTasks()) commit();
}

std::vector<std::function<void()>> FusedRasterFiles::CommitTasks() {
  Impl& m = *impl_;
  std::vector<std::function<void()>> tasks;
  for (std::optional<GeoTiffStream>* s : {&m.dsm, &m.spread, &m.ortho, &m.count, &m.labels, &m.filled}) {
    if (*s) tasks.push_back([s] { (*s)->Commit(); });
  }
  return tasks;
}

void WriteFusedRasters(const std::string& out_dir, const FusionGrid& grid, const FusedRasters& rasters,
                       const FusionFileOptions& options) {
  FusedRasterFiles files(out_dir, grid, options);
  files.Write(rasters);
  files.Commit();
}

struct CloudPlyFile::Impl {
  std::optional<PlyWriter> ply;
  std::vector<unsigned char> records;  // a chunk of points, packed
};

CloudPlyFile::CloudPlyFile(const std::string& path, const std::optional<ProjectedCrs>& crs,
                           const VerticalDatum& vertical)
    : impl_(std::make_unique<Impl>()) {
  std::vector<std::string> comments;
  if (crs) comments.push_back("crs " + vertical.Crs(*crs));
  if (crs && !vertical.ellipsoidal()) comments.push_back("z " + vertical.HeightDescription());
  impl_->ply.emplace(path,
                     std::vector<PlyProperty>{{"x", PlyType::kFloat64},
                                              {"y", PlyType::kFloat64},
                                              {"z", PlyType::kFloat64},
                                              {"label", PlyType::kUInt8},
                                              {"confidence", PlyType::kFloat32},
                                              {"intensity", PlyType::kFloat32},
                                              {"residual", PlyType::kFloat32},
                                              {"pair", PlyType::kUInt16}},
                     comments);
}

CloudPlyFile::~CloudPlyFile() = default;

void CloudPlyFile::Add(const PointCloud& c) {
  // The constructor's layout, packed here a few thousand points at a time: x y z, label, confidence,
  // intensity, residual, pair.
  constexpr std::size_t kRecord = 3 * 8 + 1 + 3 * 4 + 2, kChunk = 4096;
  static_assert(kRecord == 39);
  unsigned char* out = nullptr;
  std::vector<unsigned char>& records = impl_->records;
  const auto put = [&out](const auto& value) {
    std::memcpy(out, &value, sizeof(value));
    out += sizeof(value);
  };
  for (std::size_t begin = 0; begin < c.size(); begin += kChunk) {
    const std::size_t n = std::min(kChunk, c.size() - begin);
    records.resize(n * kRecord);
    out = records.data();
    for (std::size_t i = begin; i < begin + n; ++i) {
      put(c.easting_m[i]);
      put(c.northing_m[i]);
      put(c.height_m[i]);
      put(c.label[i]);
      put(c.confidence[i]);
      put(c.intensity[i]);
      put(c.residual_m[i]);
      put(c.pair_id[i]);
    }
    impl_->ply->AddRecords(records, static_cast<std::int64_t>(n));
  }
}

void CloudPlyFile::Commit() { impl_->ply->Commit(); }

struct CloudLasFile::Impl {
  std::optional<LasWriter> las;
};

CloudLasFile::CloudLasFile(const std::string& path, const std::optional<ProjectedCrs>& crs,
                           const VerticalDatum& vertical)
    : impl_(std::make_unique<Impl>()) {
  LasWriterOptions options;
  options.generating_software = std::string("satstereo ") + LibraryVersion();
  if (crs) options.wkt = CrsWkt(vertical.Crs(*crs), WktVersion::kWkt1);
  impl_->las.emplace(path, options);
}

CloudLasFile::~CloudLasFile() = default;

void CloudLasFile::Add(const PointCloud& c) {
  for (std::size_t i = 0; i < c.size(); ++i) {
    LasPoint p;
    p.x = c.easting_m[i];
    p.y = c.northing_m[i];
    p.z = c.height_m[i];
    const float intensity = std::isfinite(c.intensity[i]) ? std::clamp(c.intensity[i], 0.0f, 65535.0f) : 0.0f;
    p.intensity = static_cast<std::uint16_t>(std::lround(intensity));
    p.classification = AsprsClassOfLabel(c.label[i]);
    p.user_data = c.label[i];
    p.point_source_id = c.pair_id[i];
    impl_->las->Add(p);
  }
}

void CloudLasFile::Commit() { impl_->las->Commit(); }

void WriteCloudPly(const std::string& path, const std::vector<const PointCloud*>& clouds) {
  std::optional<ProjectedCrs> crs;
  for (const PointCloud* c : clouds) {
    if (!c->empty()) {
      crs = c->crs;
      break;
    }
  }
  CloudPlyFile file(path, crs);
  for (const PointCloud* c : clouds) file.Add(*c);
  file.Commit();
}

}  // namespace satstereo
