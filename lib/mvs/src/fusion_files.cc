#include "satstereo/mvs/fusion_files.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "satstereo/core/atomic_output.h"
#include "satstereo/core/calendar.h"
#include "satstereo/core/error.h"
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

// QGIS's style of labels.tif (labels.qml beside it, which QGIS loads as the layer's default style): a
// paletted renderer of the codes the mosaic holds, named. A GeoTIFF's colour table of a byte band
// has 256 entries, and QGIS lists every one in the legend.
void WriteQgisLabelStyle(const std::string& path, const std::array<bool, 256>& used) {
  AtomicOutput output(path);
  {
    std::ofstream out(output.temp_path());
    out << "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n"
        << "<qgis version=\"3.22.0\" styleCategories=\"Symbology\">\n"
        << "  <pipe>\n"
        << "    <rasterrenderer type=\"paletted\" band=\"1\" opacity=\"1\" alphaBand=\"-1\" nodataColor=\"\">\n"
        << "      <rasterTransparency/>\n"
        << "      <colorPalette>\n";
    for (int code = 1; code < 256; ++code) {  // 0: no data, transparent
      if (!used[static_cast<std::size_t>(code)]) continue;
      const auto c = LabelColor(static_cast<std::uint8_t>(code));
      const char* name = LabelName(static_cast<std::uint8_t>(code));
      char colour[8];
      std::snprintf(colour, sizeof(colour), "#%02x%02x%02x", c[0], c[1], c[2]);
      out << "        <paletteEntry value=\"" << code << "\" color=\"" << colour << "\" alpha=\"255\" label=\""
          << (name ? name : std::to_string(code).c_str()) << "\"/>\n";
    }
    out << "      </colorPalette>\n"
        << "    </rasterrenderer>\n"
        << "  </pipe>\n"
        << "</qgis>\n";
    out.flush();
    if (!out) throw Error(ErrorCategory::kIo, path + ": cannot write (disk full?)");
  }
  output.Commit();
}

}  // namespace

struct FusedRasterFiles::Impl {
  std::string qgis_style;  // labels.qml
  std::optional<GeoTiffStream> dsm, spread, ortho, labels, count, filled, uncertainty, change;
  Image<std::uint16_t> pairs;          // the pair counts as UInt16, kept from tile to tile
  Image<std::uint8_t> flags;           // filled.tif's values
  std::array<bool, 256> codes_used{};  // by labels.tif's cells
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
    impl_->qgis_style = (dir / "labels.qml").string();
  }
  GeoTiffOptions count;
  count.nodata = 0;  // no point in the cell
  count.bands = {{"points in the cell", "points"}, {"distinct pairs among the points in the cell", "pairs"}};
  impl_->count.emplace((dir / "count.tif").string(), w, h, 2, PixelType::kUInt16, horizontal, count);
  GeoTiffOptions uncertainty = heights;
  uncertainty.bands = {{"68 % bound of |height error|: the error of 68 % of such cells is below it", "m"},
                       {"90 % bound of |height error|: the error of 90 % of such cells is below it", "m"}};
  impl_->uncertainty.emplace((dir / "uncertainty.tif").string(), w, h, 2, PixelType::kFloat32, horizontal, uncertainty);
  if (options.change) {
    GeoTiffOptions change;
    change.nodata = 0;  // no change
    change.bands = {{"date of a change of height (YYYYMMDD, UTC): the first pair that sees the latest state", ""}};
    impl_->change.emplace((dir / "change.tif").string(), w, h, 1, PixelType::kUInt32, horizontal, change);
  }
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
  m.uncertainty->Write<float>(1, r.col0, r.row0, r.bound68.view());
  m.uncertainty->Write<float>(2, r.col0, r.row0, r.bound90.view());
  if (m.change) m.change->Write<std::uint32_t>(1, r.col0, r.row0, r.change.view());
  if (m.labels) {
    m.labels->Write<std::uint8_t>(1, r.col0, r.row0, r.labels.view());
    for (int y = 0; y < r.labels.height(); ++y) {
      const std::uint8_t* row = r.labels.row(y);
      for (int x = 0; x < r.labels.width(); ++x) m.codes_used[row[x]] = true;
    }
  }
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
  if (m.labels) {
    // The legend of the codes the mosaic holds (no data, 0, among them when there are empty cells).
    m.labels->SetColorTable(LabelColorTable(m.codes_used));
    std::vector<std::string> names = LabelCategoryNames();
    names.resize(std::max(names.size(), std::size_t{256}));
    for (std::size_t code = 0; code < names.size(); ++code) {
      if (!m.codes_used[code]) names[code].clear();
    }
    while (!names.empty() && names.back().empty()) names.pop_back();
    m.labels->SetCategoryNames(names);
    tasks.push_back([&m] { WriteQgisLabelStyle(m.qgis_style, m.codes_used); });
  }
  for (std::optional<GeoTiffStream>* s :
       {&m.dsm, &m.uncertainty, &m.spread, &m.ortho, &m.count, &m.labels, &m.change, &m.filled}) {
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
  // "scalar_<name>": CloudCompare's name for a scalar field (it writes its own so), which it loads
  // as <name> without a dialog; a property of another name it drops. Intensity is one it knows.
  impl_->ply.emplace(path,
                     std::vector<PlyProperty>{{"x", PlyType::kFloat64},
                                              {"y", PlyType::kFloat64},
                                              {"z", PlyType::kFloat64},
                                              {"scalar_label", PlyType::kUInt8},
                                              {"scalar_confidence", PlyType::kFloat32},
                                              {"intensity", PlyType::kFloat32},
                                              {"scalar_residual", PlyType::kFloat32},
                                              {"scalar_pair", PlyType::kUInt16}},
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
  std::vector<double> pair_gps_times;  // by pair id
};

CloudLasFile::CloudLasFile(const std::string& path, const std::optional<ProjectedCrs>& crs,
                           const VerticalDatum& vertical, std::vector<double> pair_times_utc_days)
    : impl_(std::make_unique<Impl>()) {
  LasWriterOptions options;
  options.generating_software = std::string("satstereo ") + LibraryVersion();
  if (crs) {
    options.wkt = vertical.ellipsoidal() ? CrsWkt1WithEllipsoidalHeights(vertical.Crs(*crs))
                                         : CrsWkt(vertical.Crs(*crs), WktVersion::kWkt1);
  }
  options.adjusted_standard_gps_time = true;
  options.extra_bytes = {{"confidence", "matching confidence, 0 - 1"}, {"residual", "rays' closest distance, m"}};
  for (const double days : pair_times_utc_days) {
    impl_->pair_gps_times.push_back(std::isfinite(days) ? AdjustedStandardGpsTime(days) : 0.0);
  }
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
    const std::vector<double>& times = impl_->pair_gps_times;
    p.gps_time = c.pair_id[i] < times.size() ? times[c.pair_id[i]] : 0.0;
    p.extra[0] = c.confidence[i];
    p.extra[1] = c.residual_m[i];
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
