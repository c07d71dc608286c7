#include "satstereo/mvs/fusion_files.h"

#include <filesystem>

#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/label_colors.h"
#include "satstereo/io/ply_writer.h"

namespace satstereo {

void WriteFusedRasters(const std::string& out_dir, const FusionGrid& grid, const FusedRasters& rasters,
                       const FusionFileOptions& options) {
  const std::filesystem::path dir(out_dir);
  GeoReference geo;
  geo.geotransform = grid.Geotransform();
  geo.crs = grid.Crs();
  GeoTiffOptions heights;
  heights.nodata = std::numeric_limits<double>::quiet_NaN();
  WriteGeoTiff<float>((dir / "dsm.tif").string(), rasters.dsm.view(), geo, heights);
  WriteGeoTiff<float>((dir / "spread.tif").string(), rasters.mad.view(), geo, heights);
  if (options.labels) {
    GeoTiffOptions labels;
    labels.nodata = 0;
    labels.color_table = LabelColorTable();
    WriteGeoTiff<std::uint8_t>((dir / "labels.tif").string(), rasters.labels.view(), geo, labels);
  }
  Image<std::uint16_t> pairs(rasters.pairs.width(), rasters.pairs.height());
  for (int y = 0; y < pairs.height(); ++y) {
    for (int x = 0; x < pairs.width(); ++x) pairs(x, y) = rasters.pairs(x, y);
  }
  WriteGeoTiff<std::uint16_t>((dir / "count.tif").string(), {rasters.count.view(), pairs.view()}, geo);
  if (options.filled) WriteGeoTiff<std::uint8_t>((dir / "filled.tif").string(), rasters.filled.view(), geo);
}

void WriteCloudPly(const std::string& path, const std::vector<const PointCloud*>& clouds) {
  std::vector<std::string> comments;
  for (const PointCloud* c : clouds) {
    if (!c->empty()) {
      comments.push_back("crs EPSG:" + std::to_string(c->zone.Epsg()));
      break;
    }
  }
  PlyWriter ply(path,
                {{"x", PlyType::kFloat64},
                 {"y", PlyType::kFloat64},
                 {"z", PlyType::kFloat64},
                 {"label", PlyType::kUInt8},
                 {"confidence", PlyType::kFloat32},
                 {"intensity", PlyType::kFloat32},
                 {"residual", PlyType::kFloat32},
                 {"pair", PlyType::kUInt16}},
                comments);
  for (const PointCloud* c : clouds) {
    for (std::size_t i = 0; i < c->size(); ++i) {
      const double values[] = {
          c->easting_m[i],  c->northing_m[i], c->height_m[i],   static_cast<double>(c->label[i]),
          c->confidence[i], c->intensity[i],  c->residual_m[i], static_cast<double>(c->pair_id[i])};
      ply.AddPoint(values);
    }
  }
  ply.Commit();
}

}  // namespace satstereo
