// The benchmarks' metrics: stereo (EPE, D1, bad-pixel rates, IoUs) on arrays, DSM (after the 3-D
// translation registration) on raster files, as the CLI's JSON reports them.

#include <pybind11/stl.h>

#include <filesystem>
#include <string>

#include "bindings.h"
#include "satstereo/eval/dsm_metrics.h"
#include "satstereo/eval/report_json.h"
#include "satstereo/eval/stereo_metrics.h"
#include "satstereo/eval/uncertainty_calibration.h"
#include "satstereo/io/options_json.h"
#include "satstereo/io/raster_dataset.h"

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
  m.def(
      "eval_uncertainty",
      [](const Path& run_dir, const Path& ground_truth, const py::kwargs& options) {
        const DsmEvalOptions o = OptionsFrom<DsmEvalOptions>(options, "eval_uncertainty");
        const UncertaintyCalibration c = WithoutGil(nullptr, [&] {
          return CalibrateUncertainty(SamplesAgainstTruthDsm(run_dir.string(), ground_truth.string(), o));
        });
        return PyOf(RecordToJson(c));
      },
      py::arg("run_dir"), py::arg("ground_truth"),
      "How well a finished run's uncertainty.tif predicts its errors against a truth DSM (eval_dsm's registration): "
      "the shares of cells within their 68 % and 90 % bounds and the reliability diagram per decile. Keyword "
      "arguments: DsmEvalOptions' fields. Returns the dict `satstereo eval uncertainty --json` prints.");
  m.def(
      "read_run_rasters",
      [](const Path& run_path) {
        const std::filesystem::path dir(run_path.string());
        py::dict d;
        // Each file's bands under their names; a file the run did not write is left out.
        const auto band = [&](const char* file, int b, const char* name, auto sample) {
          const std::filesystem::path path = dir / file;
          if (!std::filesystem::exists(path)) return;
          const RasterDataset raster(path.string());
          using T = decltype(sample);
          d[name] = ArrayOf(raster.Read<T>(b, {0, 0, raster.width(), raster.height()}));
          if (!d.contains("geotransform") && raster.geotransform()) d["geotransform"] = *raster.geotransform();
        };
        band("dsm.tif", 1, "dsm", float{});
        band("labels.tif", 1, "labels", std::uint8_t{});
        band("count.tif", 1, "count", std::uint16_t{});
        band("count.tif", 2, "pairs", std::uint16_t{});
        band("spread.tif", 1, "spread", float{});
        band("uncertainty.tif", 1, "bound68", float{});
        band("uncertainty.tif", 2, "bound90", float{});
        band("ortho.tif", 1, "ortho", float{});
        band("filled.tif", 1, "filled", std::uint8_t{});
        band("change.tif", 1, "change", std::uint32_t{});
        if (!d.contains("dsm")) throw Error(ErrorCategory::kIo, (dir / "dsm.tif").string() + ": no such file");
        return d;
      },
      py::arg("run_dir"),
      "A finished run's rasters as arrays: dsm (float32, NaN empty), labels (uint8), count and pairs (uint16), "
      "spread, bound68 and bound90 (float32: uncertainty.tif's 68 % and 90 % bounds of |height error|, metres), "
      "ortho, filled (uint8, with hole filling), change (uint32 YYYYMMDD, with a change policy), and the grid's "
      "geotransform; a file the run did not write is left out.");
}

}  // namespace satstereo::python
