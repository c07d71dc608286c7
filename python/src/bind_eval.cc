// The benchmarks' metrics: stereo (EPE, D1, bad-pixel rates, IoUs) on arrays, DSM (after the 3-D
// translation registration) on raster files, as the CLI's JSON reports them.

#include <pybind11/stl.h>

#include <string>

#include "bindings.h"
#include "satstereo/eval/dsm_metrics.h"
#include "satstereo/eval/report_json.h"
#include "satstereo/eval/stereo_metrics.h"
#include "satstereo/io/options_json.h"

namespace satstereo::python {

void BindEval(py::module_& m) {
  m.def(
      "eval_stereo",
      [](const py::handle& disparity, const py::handle& ground_truth, const py::object& mask, const py::object& labels,
         const py::object& ground_truth_labels, const py::kwargs& options) {
        const StereoEvalOptions o = OptionsFrom<StereoEvalOptions>(options, "eval_stereo");
        const auto d = ImageOf<float>(disparity, "disparity"), t = ImageOf<float>(ground_truth, "ground_truth");
        std::optional<ArrayImage<std::uint8_t>> mk, lab, tl;
        if (!mask.is_none()) mk = ImageOf<std::uint8_t>(mask, "mask");
        if (!labels.is_none()) lab = ImageOf<std::uint8_t>(labels, "labels");
        if (!ground_truth_labels.is_none()) tl = ImageOf<std::uint8_t>(ground_truth_labels, "ground_truth_labels");
        const auto view = [](const std::optional<ArrayImage<std::uint8_t>>& a) {
          return a ? a->view : ImageView<const std::uint8_t>();
        };
        const StereoMetrics s =
            WithoutGil(nullptr, [&] { return EvaluateStereo(d.view, t.view, view(mk), view(lab), view(tl), o); });
        return PyOf(RecordToJson(s));
      },
      py::arg("disparity"), py::arg("ground_truth"), py::kw_only(), py::arg("mask") = py::none(),
      py::arg("labels") = py::none(), py::arg("ground_truth_labels") = py::none(),
      "Stereo metrics of a disparity map against the truth (float32 arrays, x_right = x_left - d, NaN = invalid): "
      "EPE, D1 (> 3 px), bad-pixel rates, density; with labels, per-class IoUs, mIoU and the combined mIoU. mask: "
      "uint8, non-zero = scored. Keyword arguments: StereoEvalOptions' fields. Returns the dict `satstereo eval "
      "stereo --json` prints.");
  m.def(
      "eval_dsm",
      [](const Path& dsm, const Path& ground_truth, const Path& labels, const Path& ground_truth_labels,
         const py::kwargs& options) {
        const DsmEvalOptions o = OptionsFrom<DsmEvalOptions>(options, "eval_dsm");
        const DsmMetrics s = WithoutGil(nullptr, [&] {
          return EvaluateDsmFiles(dsm.string(), ground_truth.string(), o, labels.string(),
                                  ground_truth_labels.string());
        });
        return PyOf(RecordToJson(s));
      },
      py::arg("dsm"), py::arg("ground_truth"), py::kw_only(), py::arg("labels") = "",
      py::arg("ground_truth_labels") = "",
      "DSM metrics of a DSM file against a truth file (any CRS: the DSM is warped onto the truth's grid), after a "
      "3-D translation registration: median |dZ|, RMSE, NMAD, completeness and correctness (< 1 m), per class and "
      "the combined mIoU with labels. Keyword arguments: DsmEvalOptions' fields. Returns the dict `satstereo eval "
      "dsm --json` prints.");
}

}  // namespace satstereo::python
