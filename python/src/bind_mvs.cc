// Multi-view stereo on arrays: triangulation of a rectified disparity map into a point cloud, median
// fusion of point clouds onto a grid, and pair selection with each pair's figures and reasons.

#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "bindings.h"
#include "satstereo/geo/projected_crs.h"
#include "satstereo/io/options_json.h"
#include "satstereo/mvs/fusion.h"
#include "satstereo/mvs/pair_selection.h"
#include "satstereo/mvs/pair_selection_json.h"
#include "satstereo/mvs/triangulation.h"
#include "satstereo/mvs/view_files.h"
#include "satstereo/mvs/view_geometry.h"

namespace satstereo::python {

namespace {

// EPSG code 0: the UTM zone of (lon, lat).
ProjectedCrs CrsOf(int epsg, double lon, double lat) {
  return epsg != 0 ? ProjectedCrs::FromEpsg(epsg) : ProjectedCrs(UtmZoneOf(lon, lat));
}

template <typename T>
py::array_t<T> VectorArray(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

py::dict CloudDict(const PointCloud& c) {
  py::dict d;
  d["epsg"] = c.crs.Epsg();
  d["easting"] = VectorArray(c.easting_m);
  d["northing"] = VectorArray(c.northing_m);
  d["height"] = VectorArray(c.height_m);
  d["label"] = VectorArray(c.label);
  d["intensity"] = VectorArray(c.intensity);
  d["confidence"] = VectorArray(c.confidence);
  d["residual"] = VectorArray(c.residual_m);
  d["pair"] = VectorArray(c.pair_id);
  return d;
}

template <typename T>
std::vector<T> VectorOf(const py::dict& d, const char* key, std::size_t n, T fill) {
  if (!d.contains(key) || d[key].is_none()) return std::vector<T>(n, fill);
  if constexpr (std::is_integral_v<T>) {
    const py::array values = py::array::ensure(d[key]);
    if (!values) throw py::error_already_set();
    CheckValuesFit<T>(values, std::string("a cloud's ") + key);
  }
  const auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(d[key]);
  if (!a || static_cast<std::size_t>(a.size()) != n) {
    throw Error(ErrorCategory::kInvalidInput, std::string("a cloud's ") + key + " must have one value per point");
  }
  return std::vector<T>(a.data(), a.data() + n);
}

PointCloud CloudOf(const py::dict& d, int epsg) {
  for (const char* key : {"easting", "northing", "height"}) {
    if (!d.contains(key)) throw Error(ErrorCategory::kInvalidInput, std::string("a cloud needs ") + key);
  }
  PointCloud c;
  const std::size_t n = static_cast<std::size_t>(py::len(d["height"]));
  c.crs = ProjectedCrs::FromEpsg(d.contains("epsg") ? d["epsg"].cast<int>() : epsg);
  c.easting_m = VectorOf<double>(d, "easting", n, 0);
  c.northing_m = VectorOf<double>(d, "northing", n, 0);
  c.height_m = VectorOf<double>(d, "height", n, 0);
  c.label = VectorOf<std::uint8_t>(d, "label", n, kNoLabel);
  c.intensity = VectorOf<float>(d, "intensity", n, 0.0f);
  c.confidence = VectorOf<float>(d, "confidence", n, 1.0f);
  c.residual_m = VectorOf<float>(d, "residual", n, 0.0f);
  c.pair_id = VectorOf<std::uint16_t>(d, "pair", n, 0);
  c.change_only.assign(n, 0);
  return c;
}

}  // namespace

void BindMvs(py::module_& m) {
  m.def(
      "triangulate",
      [](const py::handle& disparity, const RpcModel& left_rpc, const RpcModel& right_rpc, const py::dict& rectified,
         int epsg, int pair_id, const py::object& labels, const py::object& intensity, const py::object& confidence,
         const py::kwargs& options) {
        if (pair_id < 0 || pair_id > 65535) {
          throw Error(
              ErrorCategory::kInvalidInput,
              "triangulate: pair_id must be in [0, 65535] (points keep it as uint16), got " + std::to_string(pair_id));
        }
        const TriangulationOptions o = OptionsFrom<TriangulationOptions>(options, "triangulate");
        StereoGeometry g;
        g.left = &left_rpc;
        g.right = &right_rpc;
        g.left_map = Matrix3Of(rectified["left_map"], "left_map");
        g.right_map = Matrix3Of(rectified["right_map"], "right_map");
        g.min_h_m = rectified["min_h"].cast<double>();
        g.max_h_m = rectified["max_h"].cast<double>();
        const auto d = ImageOf<float>(disparity, "disparity");
        std::optional<ArrayImage<std::uint8_t>> lab;
        std::optional<ArrayImage<float>> in, conf;
        TriangulationLayers layers;
        if (!labels.is_none()) layers.labels = (lab = ImageOf<std::uint8_t>(labels, "labels"))->view;
        if (!intensity.is_none()) layers.intensity = (in = ImageOf<float>(intensity, "intensity"))->view;
        if (!confidence.is_none()) layers.confidence = (conf = ImageOf<float>(confidence, "confidence"))->view;
        const ProjectedCrs crs = CrsOf(epsg, left_rpc.lon_off, left_rpc.lat_off);
        TriangulationSummary s;
        const PointCloud cloud = WithoutGil(nullptr, [&] {
          return TriangulateDisparity(g, d.view, crs, static_cast<std::uint16_t>(pair_id), layers, o, &s);
        });
        py::dict out = CloudDict(cloud);
        out["summary"] = PyOf(RecordToJson(s));
        return out;
      },
      py::arg("disparity"), py::arg("left_rpc"), py::arg("right_rpc"), py::arg("rectified"), py::kw_only(),
      py::arg("epsg") = 0, py::arg("pair_id") = 0, py::arg("labels") = py::none(), py::arg("intensity") = py::none(),
      py::arg("confidence") = py::none(),
      "The 3-D points of a rectified disparity map (float32, x_right = x_left - d, NaN = invalid).\n\n"
      "rectified: rectify_tile's dict (left_map, right_map, min_h, max_h). epsg: the projected CRS of the points "
      "(any EPSG code in metres; 0: the UTM zone of the left RPC's centre). labels, intensity, confidence: "
      "rectified left layers carried by the points. Keyword arguments: TriangulationOptions' fields.\n"
      "Returns a cloud: {epsg, easting, northing (metres), height (metres above the WGS 84 ellipsoid), label, "
      "intensity, confidence, residual (metres between the two rays), pair, summary}, in row-major pixel order.");

  m.def(
      "fuse",
      [](const py::list& clouds, double resolution, int epsg, const std::optional<std::array<double, 4>>& bounds,
         const std::vector<double>& pair_days, const std::vector<double>& pair_angles, const py::object& progress,
         const py::kwargs& options) {
        const FusionOptions o = OptionsFrom<FusionOptions>(options, "fuse");
        if (clouds.empty()) throw Error(ErrorCategory::kInvalidInput, "fuse: no point cloud");
        std::vector<CloudChunk> chunks;
        MapBounds box{1e300, 1e300, -1e300, -1e300};
        for (const auto& c : clouds) {
          auto cloud = std::make_shared<PointCloud>(CloudOf(c.cast<py::dict>(), epsg));
          const MapBounds b = BoundsOf(*cloud);
          if (!b.empty())
            box = {std::min(box.min_e, b.min_e), std::min(box.min_n, b.min_n), std::max(box.max_e, b.max_e),
                   std::max(box.max_n, b.max_n)};
          chunks.push_back(InMemoryChunk(std::move(cloud)));
        }
        if (bounds) box = {(*bounds)[0], (*bounds)[1], (*bounds)[2], (*bounds)[3]};
        const FusionGrid grid = MakeFusionGrid(chunks.front().cloud->crs, box, resolution);
        PyProgress p(progress);
        FusionSummary s;
        const FusionPairs pairs{pair_days, pair_angles};
        FusedRasters r = WithoutGil(&p, [&] { return FuseInMemory(grid, chunks, o, &s, p.progress(), pairs); });
        py::dict d;
        d["dsm"] = ArrayOf(std::move(r.dsm));
        d["labels"] = ArrayOf(std::move(r.labels));
        d["count"] = ArrayOf(std::move(r.count));
        d["pairs"] = ArrayOf(std::move(r.pairs));
        d["spread"] = ArrayOf(std::move(r.mad));
        d["ortho"] = ArrayOf(std::move(r.ortho));
        d["filled"] = ArrayOf(std::move(r.filled));
        d["bound68"] = ArrayOf(std::move(r.bound68));
        d["bound90"] = ArrayOf(std::move(r.bound90));
        d["change"] = ArrayOf(std::move(r.change));
        d["geotransform"] = grid.Geotransform();
        d["crs"] = grid.Crs();
        d["summary"] = PyOf(RecordToJson(s));
        return d;
      },
      py::arg("clouds"), py::arg("resolution") = 0.5, py::kw_only(), py::arg("epsg") = 0,
      py::arg("bounds") = py::none(), py::arg("pair_days") = std::vector<double>{},
      py::arg("pair_angles") = std::vector<double>{}, py::arg("progress") = py::none(),
      "Median fusion of point clouds (triangulate's dicts, one CRS) onto a north-up grid of `resolution` metres "
      "whose corners are multiples of it, over bounds (e_min, n_min, e_max, n_max; default: the clouds'). "
      "pair_days: each pair's date by pair id (UTC days since 1970, NaN unknown), for change_policy; pair_angles: "
      "each pair's intersection angle (degrees), for the height bounds. Keyword arguments: FusionOptions' fields. "
      "Returns {dsm (float32, NaN empty), labels (uint8, 0 empty), count, pairs, "
      "spread, ortho, filled, bound68 and bound90 (float32: the 68 % and 90 % bounds of |height error|, metres, NaN "
      "empty), change (uint32: YYYYMMDD of a change between the dates, 0 none), geotransform (GDAL's), crs, "
      "summary}.");

  m.def(
      "select_pairs",
      [](const std::vector<std::string>& images, const std::optional<std::array<double, 4>>& aoi,
         const std::optional<std::array<double, 2>>& height_range, const py::kwargs& options) {
        const PairSelectionOptions o = OptionsFrom<PairSelectionOptions>(options, "select_pairs");
        std::vector<ViewInfo> views;
        for (const std::string& i : images) views.push_back(ReadViewInfo(ParseImageSpec(i)));
        if (views.empty()) throw Error(ErrorCategory::kInvalidInput, "select_pairs: no image");
        // As `satstereo pairs`: the mean height offset +- 50 m, the images' common footprint.
        double h = 0;
        for (const ViewInfo& v : views) h += v.rpc.height_off / static_cast<double>(views.size());
        const double min_h = height_range ? (*height_range)[0] : h - 50,
                     max_h = height_range ? (*height_range)[1] : h + 50;
        const GroundVolume volume = aoi ? GroundVolume{(*aoi)[0], (*aoi)[2], (*aoi)[1], (*aoi)[3], min_h, max_h}
                                        : CommonFootprint(views, 0.5 * (min_h + max_h), min_h, max_h);
        const PairSelection s = WithoutGil(nullptr, [&] { return SelectPairs(views, volume, o); });
        return PyOf(PairSelectionToJson(s, views));
      },
      py::arg("images"), py::kw_only(), py::arg("aoi") = py::none(), py::arg("height_range") = py::none(),
      "Measures and ranks every pair of images (paths, or 'IMAGE:RPCFILE') over aoi (lon_min, lat_min, lon_max, "
      "lat_max; default: the images' common footprint) between height_range (default: the mean of the RPCs' "
      "height offsets +- 50 m), as `satstereo pairs` does. Keyword arguments: PairSelectionOptions' fields. Returns "
      "{centre, pairs (each with "
      "its intersection angle, incidences, dates, cost and the reason it was kept or dropped), selected}.");
}

}  // namespace satstereo::python
