#pragma once

// What the binding files share: the conversions between NumPy / Python values and the library's
// images, options and JSON summaries, the progress callback, and one Bind function per file.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl/filesystem.h>

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

#include "satstereo/core/error.h"
#include "satstereo/core/image.h"
#include "satstereo/core/progress.h"
#include "satstereo/io/options_json.h"

namespace satstereo::python {

namespace py = pybind11;
// Paths: str or os.PathLike.
using Path = std::filesystem::path;

void BindErrors(py::module_& m);
void BindOptions(py::module_& m);
void BindRpc(py::module_& m);
void BindRectify(py::module_& m);
void BindMatch(py::module_& m);
void BindMvs(py::module_& m);
void BindEval(py::module_& m);
void BindPipeline(py::module_& m);

// Python values (None, bool, int, float, str, sequences, mappings, NumPy scalars) as JSON and back.
// Throws Error(kInvalidInput) naming `what` for anything else.
nlohmann::json JsonOf(py::handle value, const std::string& what = "value");
py::object PyOf(const nlohmann::json& j);

// An options struct: its C++ defaults, the Python keyword arguments over them (the C++ field names;
// a section as a dict of its own fields), then Check(). Unknown names, wrong types and values out of
// range throw Error(kInvalidInput) naming `what` and the key.
// A field whose name is a Python keyword ("lambda") is given with a trailing underscore ("lambda_"), as
// PEP 8 has it: `values` with such names as the C++ field lists spell them.
py::dict CppNames(const py::dict& values);

template <HasFields T>
T OptionsFrom(const py::dict& values, const std::string& what, T options = {}) {
  ReadOptionsJson(JsonOf(CppNames(values), what), &options, "", what);
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, what + ": " + why);
  return options;
}

// A 2-D NumPy array as an image view: no copy when its dtype is T and its rows are contiguous (any
// row stride), else one converted copy that `keep` holds. Throws Error(kInvalidInput) naming `what`
// for another number of dimensions or an empty array.
template <typename T>
struct ArrayImage {
  py::array keep;
  ImageView<const T> view;
};
template <typename T>
ArrayImage<T> ImageOf(const py::handle& array, const std::string& what);

// Throws Error(kInvalidInput) naming `what` when `a` holds a value an integral T cannot hold (NumPy's
// cast would wrap it): a negative, a value past T's maximum, a fraction, NaN.
template <typename T>
void CheckValuesFit(const py::array& a, const std::string& what);

// A 3 x 3 matrix (a rectification's map) to NumPy and back; Error(kInvalidInput) naming `what` for
// anything but a 3 x 3 array of numbers.
py::array_t<double> MatrixOf(const Eigen::Matrix3d& m);
Eigen::Matrix3d Matrix3Of(const py::handle& h, const std::string& what);

// An image as a NumPy array that owns it, without a copy (its rows keep their 64-byte aligned stride).
template <typename T>
py::array_t<T> ArrayOf(Image<T>&& image) {
  auto* owner = new Image<T>(std::move(image));
  py::capsule release(owner, [](void* p) { delete static_cast<Image<T>*>(p); });
  const auto h = static_cast<py::ssize_t>(owner->height()), w = static_cast<py::ssize_t>(owner->width());
  const auto row = static_cast<py::ssize_t>(owner->stride() * sizeof(T));
  return py::array_t<T>({h, w}, {row, static_cast<py::ssize_t>(sizeof(T))}, owner->data(), release);
}

// A Python callable progress(fraction, message) as the library's Progress: it runs with the GIL
// taken, returning False asks the computation to stop (Error(kCancelled)), None or True goes on.
// An exception it raises stops the computation too, and is raised again in place of the cancellation.
class PyProgress {
 public:
  explicit PyProgress(py::object callback) : callback_(std::move(callback)) {}
  Progress progress() { return callback_.is_none() ? Progress() : Progress(&PyProgress::Call, this); }
  // Raises the callback's own exception, if it raised one.
  void RaiseIfFailed();

 private:
  static int Call(double fraction, const char* message, void* user);
  py::object callback_;
  std::optional<py::error_already_set> error_;
};

// Runs `work` with the GIL released (threads and Dask workers run at once); an error that the
// progress callback caused is raised as the callback's exception.
template <typename F>
auto WithoutGil(PyProgress* progress, F&& work) {
  try {
    py::gil_scoped_release release;
    return work();
  } catch (const Error&) {
    if (progress != nullptr) progress->RaiseIfFailed();
    throw;
  }
}

}  // namespace satstereo::python
