// satstereo.Rpc: the RPC00B model read from any file the io module reads or built from its
// coefficients, projection and localization of arrays of any shape (the batch kernels, GIL released),
// the validation report and the 3x4 projection fit.

#include <pybind11/stl.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "bindings.h"
#include "satstereo/io/options_json.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rpc/projection_fit.h"
#include "satstereo/rpc/rpc_model.h"
#include "satstereo/rpc/rpc_validation.h"
#include "satstereo/rpc/rpc_validity.h"

namespace satstereo::python {

namespace {

// Three arrays broadcast to one shape, as contiguous float64 copies only where needed.
struct Broadcast {
  std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>> arrays;
  std::vector<py::ssize_t> shape;
};

Broadcast BroadcastOf(const py::object& a, const py::object& b, const py::object& c) {
  const py::module_ np = py::module_::import("numpy");
  const py::tuple broadcast = np.attr("broadcast_arrays")(
      np.attr("asarray")(a, "float64"), np.attr("asarray")(b, "float64"), np.attr("asarray")(c, "float64"));
  Broadcast out;
  for (const auto& x : broadcast) {
    out.arrays.push_back(np.attr("ascontiguousarray")(x).cast<py::array_t<double, py::array::c_style>>());
  }
  for (const auto& n : py::tuple(broadcast[0].attr("shape"))) out.shape.push_back(n.cast<py::ssize_t>());
  return out;
}

std::span<const double> SpanOf(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  return {a.data(), static_cast<std::size_t>(a.size())};
}

// batch(a, b, c, out1, out2) on the three inputs broadcast to one shape, GIL released: the two outputs
// as arrays of that shape.
template <typename F>
py::tuple Batch(const py::object& a, const py::object& b, const py::object& c, F&& batch) {
  const Broadcast in = BroadcastOf(a, b, c);
  py::array_t<double> first(in.shape), second(in.shape);
  const std::span<double> f(first.mutable_data(), static_cast<std::size_t>(first.size()));
  const std::span<double> s(second.mutable_data(), static_cast<std::size_t>(second.size()));
  const auto x = SpanOf(in.arrays[0]), y = SpanOf(in.arrays[1]), z = SpanOf(in.arrays[2]);
  WithoutGil(nullptr, [&] { batch(x, y, z, f, s); });
  return py::make_tuple(first, second);
}

std::string Number(double v) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", v);
  return text;
}

// {"LINE_OFF": 1.0, "LINE_NUM_COEFF": [20 numbers], ...} (numbers or GDAL's strings) as GDAL metadata.
std::map<std::string, std::string> GdalMetadataOf(const py::dict& coefficients) {
  std::map<std::string, std::string> items;
  for (const auto& [k, v] : coefficients) {
    const std::string key = py::str(k);
    if (py::isinstance<py::str>(v)) {
      items[key] = v.cast<std::string>();
    } else if (py::isinstance<py::sequence>(v) || py::isinstance<py::array>(v)) {
      std::string text;
      for (const auto& x : py::list(py::module_::import("numpy").attr("ravel")(v).attr("tolist")())) {
        if (!text.empty()) text += ' ';
        text += Number(x.cast<double>());
      }
      items[key] = text;
    } else {
      items[key] = Number(v.cast<double>());
    }
  }
  return items;
}

py::dict ReportOf(const RpcValidationReport& r) {
  py::dict d = PyOf(RecordToJson(r)).cast<py::dict>();
  d["ok"] = r.ok();
  d["brief"] = r.BriefReport();
  return d;
}

}  // namespace

void BindRpc(py::module_& m) {
  py::class_<RpcModel>(m, "Rpc",
                       "An RPC00B camera model: ground (lon, lat in degrees, WGS 84 ellipsoidal height in metres) "
                       "to image (col, row) in pixels, RPC00B convention (integers are pixel centres; GDAL's RPC "
                       "transformer is 0.5 px apart). Immutable; thread-safe.")
      .def_static(
          "read", [](const Path& image, const Path& rpc_file) { return ReadRpc(image.string(), rpc_file.string()); },
          py::arg("image"), py::arg("rpc_file") = "",
          "The RPC of an image (its GDAL RPC metadata, RPB, _RPC.TXT or DIMAP beside it), or of `rpc_file` when "
          "given (RPC00B text, RPB, Pleiades / SPOT XML, rpcm JSON). Raises MissingRpcError or IoError.")
      .def_static(
          "from_coefficients", [](const py::dict& c) { return RpcFromGdalMetadata(GdalMetadataOf(c), "coefficients"); },
          py::arg("coefficients"),
          "A model from GDAL's RPC metadata names: LINE_OFF, SAMP_OFF, LAT_OFF, LONG_OFF, HEIGHT_OFF, the five "
          "*_SCALE, and LINE_NUM_COEFF, LINE_DEN_COEFF, SAMP_NUM_COEFF, SAMP_DEN_COEFF (20 numbers each, RPC00B "
          "order); numbers or GDAL's strings. Raises MissingRpcError for a missing or degenerate term.")
      .def(
          "coefficients",
          [](const RpcModel& rpc) {
            py::dict d;
            for (const RpcNormalizationTerm& term : kRpcNormalization) d[term.name] = rpc.*term.member;
            d["ERR_BIAS"] = rpc.err_bias_m;
            d["ERR_RAND"] = rpc.err_rand_m;
            d["LINE_NUM_COEFF"] = rpc.line.num;
            d["LINE_DEN_COEFF"] = rpc.line.den;
            d["SAMP_NUM_COEFF"] = rpc.samp.num;
            d["SAMP_DEN_COEFF"] = rpc.samp.den;
            return d;
          },
          "The model as from_coefficients takes it: GDAL's metadata names, numbers, lists of 20 for the "
          "polynomials.")
      .def_readonly("source", &RpcModel::source, "Where the model came from, for messages.")
      .def(
          "project",
          [](const RpcModel& rpc, const py::object& lon, const py::object& lat, const py::object& h) {
            return Batch(lon, lat, h, [&](auto x, auto y, auto z, auto c, auto r) {
              RefuseFarOutsideVolume(rpc, x, y, z);
              rpc.ProjectBatch(x, y, z, c, r);
            });
          },
          py::arg("lon"), py::arg("lat"), py::arg("h"),
          "(col, row) of ground points: lon, lat in degrees, h in metres above the WGS 84 ellipsoid; arrays of "
          "any shape or scalars, broadcast together (NumPy rules). The batch kernel runs with the GIL released. "
          "Raises InvalidInputError for a point more than 10 times the RPC's scales from its offsets (a "
          "polynomial's number, not a position); NaN gives NaN.")
      .def(
          "localize",
          [](const RpcModel& rpc, const py::object& col, const py::object& row, const py::object& h) {
            return Batch(col, row, h, [&](auto c, auto r, auto z, auto x, auto y) {
              RefuseFarOutsideVolume(rpc, {}, {}, z);
              rpc.LocalizeBatch(c, r, z, x, y);
              RefuseFarOutsideVolume(rpc, x, y, z);
            });
          },
          py::arg("col"), py::arg("row"), py::arg("h"),
          "(lon, lat) in degrees of pixels at heights h (metres above the ellipsoid), by Newton iterations on "
          "project to 1e-7 px; NaN where an iteration does not converge. Broadcast as project; heights and the "
          "ground points found are held to the RPC's validity volume as project's.")
      .def(
          "validate",
          [](const RpcModel& rpc) { return ReportOf(WithoutGil(nullptr, [&] { return ValidateRpc(rpc); })); },
          "The validation report (satstereo rpc check): ok, issues [{severity, check, message}], the round trip's "
          "worst pixel error, the smallest denominator.")
      .def(
          "fit_projection",
          [](const RpcModel& rpc, const std::array<double, 4>& window, double min_h, double max_h, int grid_size,
             int height_levels, int check_grid_size, int check_height_levels, int max_iterations) {
            ProjectionFitOptions o;
            o.grid_size = grid_size;
            o.height_levels = height_levels;
            o.check_grid_size = check_grid_size;
            o.check_height_levels = check_height_levels;
            o.max_iterations = max_iterations;
            const ProjectionFit fit = WithoutGil(nullptr, [&] {
              return FitProjection(rpc, ImageWindow{window[0], window[1], window[2], window[3]}, min_h, max_h, o);
            });
            py::array_t<double> P({3, 4});
            for (int r = 0; r < 3; ++r) {
              for (int c = 0; c < 4; ++c) P.mutable_at(r, c) = fit.P(r, c);
            }
            py::dict d = PyOf(RecordToJson(fit.summary)).cast<py::dict>();
            d["P"] = P;
            d["frame_origin"] =
                py::make_tuple(fit.frame.origin().lon_deg, fit.frame.origin().lat_deg, fit.frame.origin().h_m);
            return d;
          },
          py::arg("window"), py::arg("min_h"), py::arg("max_h"),
          py::arg("grid_size") = ProjectionFitOptions{}.grid_size,
          py::arg("height_levels") = ProjectionFitOptions{}.height_levels,
          py::arg("check_grid_size") = ProjectionFitOptions{}.check_grid_size,
          py::arg("check_height_levels") = ProjectionFitOptions{}.check_height_levels,
          py::arg("max_iterations") = ProjectionFitOptions{}.max_iterations,
          "The 3x4 projection P fitted (Ceres) to the RPC over window (x, y, width, height in pixels) and the "
          "heights [min_h, max_h]: P maps homogeneous ENU metres of the local frame at frame_origin (lon, lat, "
          "h) to homogeneous pixels. rms_px and max_px are measured on a denser, offset check grid.")
      .def(
          "_project_seconds_in_cpp",
          [](const RpcModel& rpc, const py::array_t<double, py::array::c_style | py::array::forcecast>& lon,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& lat,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& h, int repeats) {
            std::vector<double> col(static_cast<std::size_t>(lon.size())), row(col.size());
            py::list seconds;
            for (int k = 0; k < repeats; ++k) {
              const auto start = std::chrono::steady_clock::now();
              WithoutGil(nullptr, [&] { rpc.ProjectBatch(SpanOf(lon), SpanOf(lat), SpanOf(h), col, row); });
              seconds.append(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
            }
            return seconds;
          },
          py::arg("lon"), py::arg("lat"), py::arg("h"), py::arg("repeats"),
          "Benchmark helper (benchmarks/python_bench.py): the wall seconds of `repeats` ProjectBatch calls made from "
          "C++ on flat float64 arrays of one size, into C++ vectors.")
      .def("crop", &RpcModel::Crop, py::arg("x0"), py::arg("y0"),
           "The model of the window whose first pixel is full-image pixel (x0, y0).")
      .def("scale", &RpcModel::Scale, py::arg("factor"), "The model of the image resampled by `factor`.")
      .def("__repr__", [](const RpcModel& rpc) {
        return "<satstereo.Rpc of " + (rpc.source.empty() ? std::string("coefficients") : rpc.source) + ">";
      });
}

}  // namespace satstereo::python
