// The option structs as Python sees them: for each, its fields (name, default, unit, range, help)
// from the struct's one field list, and a check that fills a dict of overrides to the full, checked
// set. satstereo/_options.py makes a Python class of each from this.

#include <limits>
#include <string>

#include "bindings.h"
#include "satstereo/eval/dsm_metrics.h"
#include "satstereo/eval/stereo_metrics.h"
#include "satstereo/mvs/fusion.h"
#include "satstereo/mvs/pair_selection.h"
#include "satstereo/mvs/triangulation.h"
#include "satstereo/pipeline/pipeline_config.h"
#include "satstereo/pipeline/pipeline_config_json.h"
#include "satstereo/rectify/rectification.h"
#include "satstereo/sgm/intensity_step.h"
#include "satstereo/sgm/opencv_sgbm.h"
#include "satstereo/sgm/sgm.h"
#include "satstereo/sgm/wls_filter.h"

namespace satstereo::python {

namespace {

py::object Bound(double v) {
  if (v == kAboveZero) return py::str("> 0");
  if (!std::isfinite(v)) return py::none();
  return py::float_(v);
}

template <HasFields T>
void AddType(py::dict* schema, py::dict* checks, const char* name, const char* doc) {
  const T defaults{};
  const nlohmann::json values = OptionsToJson(defaults);
  py::list fields;
  T::Fields(defaults, [&](const Field& f, const auto&) {
    py::dict d;
    d["name"] = f.key;
    d["default"] = PyOf(values.at(f.key));
    d["unit"] = f.unit;
    d["min"] = Bound(f.min);
    d["max"] = Bound(f.max);
    d["help"] = f.help;
    fields.append(d);
  });
  py::dict entry;
  entry["doc"] = doc;
  entry["fields"] = fields;
  (*schema)[name] = entry;
  const std::string what = name;
  // (values, check): the full set with `values` over the defaults; with check, T::Check() too.
  (*checks)[name] = py::cpp_function([what](const py::dict& values, bool check) {
    if (check) return PyOf(OptionsToJson(OptionsFrom<T>(values, what)));
    T options{};
    ReadOptionsJson(JsonOf(CppNames(values), what), &options, "", what);
    return PyOf(OptionsToJson(options));
  });
}

}  // namespace

void BindOptions(py::module_& m) {
  py::dict schema, checks;
  AddType<SgmOptions>(&schema, &checks, "SgmOptions",
                      "The matcher (census cost, SGM or MGM aggregation, subpixel, checks, filters); sgm.h.");
  AddType<WlsOptions>(&schema, &checks, "WlsOptions", "OpenCV ximgproc's weighted least squares filter; wls_filter.h.");
  AddType<OpenCvSgbmOptions>(&schema, &checks, "OpenCvSgbmOptions",
                             "OpenCV's StereoSGBM, the baseline; opencv_sgbm.h.");
  AddType<RectifyOptions>(&schema, &checks, "RectifyOptions",
                          "Epipolar rectification of a tile from virtual correspondences; rectification.h.");
  AddType<TriangulationOptions>(&schema, &checks, "TriangulationOptions",
                                "Triangulation of a disparity map; triangulation.h.");
  AddType<FusionOptions>(&schema, &checks, "FusionOptions", "Median fusion of point clouds onto a grid; fusion.h.");
  AddType<PairSelectionOptions>(&schema, &checks, "PairSelectionOptions",
                                "Pair selection by geometry and date; pair_selection.h.");
  AddType<StereoEvalOptions>(&schema, &checks, "StereoEvalOptions",
                             "Disparity evaluation (EPE, D1, bad-pixel rates, IoUs); stereo_metrics.h.");
  AddType<DsmEvalOptions>(&schema, &checks, "DsmEvalOptions",
                          "DSM evaluation after a 3-D translation registration; dsm_metrics.h.");
  AddType<PipelineConfig>(&schema, &checks, "PipelineConfig",
                          "Everything satstereo dsm can be told (the README's table of keys); pipeline_config.h.");
  m.attr("_options_schema") = schema;
  m.attr("_options_check") = checks;
  // The presets of the option structs, for their Python classes.
  m.def("_sgm_satellite", [] { return PyOf(OptionsToJson(SgmOptions::Satellite())); });
  // PipelineConfig().matching as a job turns it into SgmOptions (MatchingConfig::ForTile), for one pair.
  m.def(
      "_sgm_for_tile",
      [](const py::dict& matching, const py::handle& left) {
        MatchingConfig config;
        ReadOptionsJson(JsonOf(CppNames(matching), "matching"), &config, "matching", "match");
        const ArrayImage<std::uint16_t> a = ImageOf<std::uint16_t>(left, "left");
        return PyOf(OptionsToJson(config.ForTile(MedianHorizontalStep(a.view), 1)));
      },
      py::arg("matching"), py::arg("left"));
}

}  // namespace satstereo::python
