// Rectification of one tile of a pair (epipolar maps from virtual correspondences, the disparity
// range, the SIFT pointing correction, the resampled crops) and the resampling itself.

#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "bindings.h"
#include "satstereo/io/options_json.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rectify/rectification.h"
#include "satstereo/rectify/rectify_tile.h"
#include "satstereo/rectify/resample.h"

namespace satstereo::python {

namespace {

RpcModel RpcFor(const std::string& image, const std::optional<RpcModel>& given) {
  return given ? *given : ReadRpc(image, "");
}

}  // namespace

void BindRectify(py::module_& m) {
  m.def(
      "rectify_tile",
      [](const Path& left_image, const Path& right_image, const std::array<int, 4>& tile,
         const std::optional<std::array<double, 2>>& height_range, const std::optional<RpcModel>& left_rpc,
         const std::optional<RpcModel>& right_rpc, bool correct_pointing, const Path& left_labels,
         const py::kwargs& options) {
        const RasterDataset left(left_image.string()), right(right_image.string());
        const std::optional<RasterDataset> labels =
            left_labels.empty() ? std::nullopt : std::optional<RasterDataset>(RasterDataset(left_labels.string()));
        const RpcModel l = RpcFor(left_image.string(), left_rpc), r = RpcFor(right_image.string(), right_rpc);
        TileRectifyRequest q;
        q.tile = PixelWindow{tile[0], tile[1], tile[2], tile[3]};
        q.has_height_range = height_range.has_value();
        if (height_range) {
          q.min_h = (*height_range)[0];
          q.max_h = (*height_range)[1];
        }
        q.options = OptionsFrom<RectifyOptions>(options, "rectify_tile");
        q.correct_pointing = correct_pointing;
        q.left_labels = labels ? &*labels : nullptr;
        RectifiedTile t = WithoutGil(nullptr, [&] { return RectifyTile(left, right, l, r, q); });
        py::dict d;
        d["left"] = ArrayOf(std::move(t.left));
        d["right"] = ArrayOf(std::move(t.right));
        d["left_mask"] = ArrayOf(std::move(t.left_mask));
        d["right_mask"] = ArrayOf(std::move(t.right_mask));
        d["left_labels"] = labels ? py::object(ArrayOf(std::move(t.left_labels))) : py::none();
        d["left_map"] = MatrixOf(t.rect.left_map);
        d["right_map"] = MatrixOf(t.rect.right_map);
        d["min_disparity"] = t.rect.min_disparity;
        d["max_disparity"] = t.rect.max_disparity;
        d["min_h"] = t.rect.min_h_m;
        d["max_h"] = t.rect.max_h_m;
        d["residual_rms_px"] = t.rect.residual_rms_px;
        d["residual_max_px"] = t.rect.residual_max_px;
        d["height_range_source"] = t.height_range_source;
        d["pointing"] = PyOf(RecordToJson(t.pointing));
        return d;
      },
      py::arg("left_image"), py::arg("right_image"), py::arg("tile"), py::arg("height_range") = py::none(),
      py::arg("left_rpc") = py::none(), py::arg("right_rpc") = py::none(), py::arg("correct_pointing") = true,
      py::arg("left_labels") = "",
      "Rectifies tile (x, y, width, height in pixels of the left image) of a pair of image files.\n\n"
      "height_range: (min_h, max_h) in metres above the ellipsoid, or None to measure it with SIFT. The RPCs are "
      "read from the images unless given. Keyword arguments: RectifyOptions' fields.\n"
      "Returns a dict: left, right (uint16, the crops resampled bicubically into the rectified frame, 0 outside "
      "the images), left_mask, right_mask (uint8, 255 = valid), left_labels (nearest neighbour, with "
      "left_labels), left_map, right_map (3 x 3: full-image pixel (x, y, 1) -> rectified pixel (u, v, 1)), "
      "min_disparity, "
      "max_disparity (inclusive, x_right = x_left - d), min_h, max_h, the epipolar residuals, "
      "height_range_source and pointing (the SIFT correction: applied, shift_px, ...).");
  m.def(
      "resample",
      [](const Path& image, const py::handle& map, int width, int height, bool nearest) {
        const RasterDataset source(image.string());
        const Eigen::Matrix3d h = Matrix3Of(map, "map");
        if (nearest) {
          return py::make_tuple(ArrayOf(WithoutGil(nullptr, [&] { return ResampleNearest(source, h, width, height); })),
                                py::none());
        }
        Image<std::uint8_t> mask;
        Image<std::uint16_t> out =
            WithoutGil(nullptr, [&] { return ResampleBicubic(source, h, width, height, &mask); });
        return py::make_tuple(ArrayOf(std::move(out)), ArrayOf(std::move(mask)));
      },
      py::arg("image"), py::arg("map"), py::arg("width"), py::arg("height"), py::arg("nearest") = false,
      "Resamples an image file through map (3 x 3: full-image pixel (x, y, 1) -> output pixel (u, v, 1); output "
      "pixel (u, v) takes the image at map^-1 (u, v)): (uint16 image, uint8 "
      "mask with 255 = valid), bicubic; with nearest, (the nearest pixel's values as uint8, None), for labels.");
}

}  // namespace satstereo::python
