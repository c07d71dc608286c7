#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>

#include "bindings.h"

namespace satstereo::python {

nlohmann::json JsonOf(py::handle value, const std::string& what) {
  if (value.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) return value.cast<std::int64_t>();
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::array>(value)) return JsonOf(value.attr("tolist")(), what);
  // NumPy scalars and anything else with a number's protocol.
  if (py::hasattr(value, "dtype") && py::hasattr(value, "item")) return JsonOf(value.attr("item")(), what);
  if (py::isinstance<py::dict>(value)) {
    nlohmann::json object = nlohmann::json::object();
    for (const auto& [k, v] : value.cast<py::dict>()) {
      const std::string key = py::str(k);
      object[key] = JsonOf(v, what + "." + key);
    }
    return object;
  }
  if (py::isinstance<py::sequence>(value)) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& item : value.cast<py::sequence>()) list.push_back(JsonOf(item, what));
    return list;
  }
  throw Error(ErrorCategory::kInvalidInput,
              what + ": a " + std::string(py::str(value.get_type().attr("__name__"))) + " is not an option value");
}

py::dict CppNames(const py::dict& values) {
  const py::object is_keyword = py::module_::import("keyword").attr("iskeyword");
  py::dict out;
  for (const auto& [k, v] : values) {
    std::string key = py::str(k);
    if (key.size() > 1 && key.back() == '_' && is_keyword(key.substr(0, key.size() - 1)).cast<bool>()) key.pop_back();
    out[py::str(key)] = v;
  }
  return out;
}

py::object PyOf(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
    case nlohmann::json::value_t::discarded: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list list;
      for (const auto& v : j) list.append(PyOf(v));
      return list;
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (const auto& [k, v] : j.items()) dict[py::str(k)] = PyOf(v);
      return dict;
    }
    case nlohmann::json::value_t::binary: break;
  }
  return py::none();
}

template <typename T>
void CheckValuesFit(const py::array& a, const std::string& what) {
  if constexpr (std::is_integral_v<T>) {
    if (a.dtype().is(py::dtype::of<T>()) || a.size() == 0 || a.dtype().kind() == 'b') return;
    // NumPy's cast would wrap 300 to 44 and cut 2.5 to 2: a value T cannot hold is named instead.
    const py::module_ np = py::module_::import("numpy");
    const double lo = np.attr("min")(a).cast<double>(), hi = np.attr("max")(a).cast<double>();
    const bool whole = a.dtype().kind() != 'f' || np.attr("all")(np.attr("equal")(np.attr("floor")(a), a)).cast<bool>();
    const bool low_fits = lo >= static_cast<double>(std::numeric_limits<T>::min());
    if (!low_fits || !(hi <= static_cast<double>(std::numeric_limits<T>::max())) || !whole) {
      throw Error(ErrorCategory::kInvalidInput,
                  what + " holds " +
                      (whole ? std::to_string(static_cast<long long>(low_fits ? hi : lo)) : std::string("fractions")) +
                      ", which a " + std::string(py::str(py::dtype::of<T>())) + " cannot hold (" +
                      std::to_string(std::numeric_limits<T>::min()) + " - " +
                      std::to_string(std::numeric_limits<T>::max()) + ")");
    }
  }
}

template void CheckValuesFit<std::uint8_t>(const py::array&, const std::string&);
template void CheckValuesFit<std::uint16_t>(const py::array&, const std::string&);

template <typename T>
ArrayImage<T> ImageOf(const py::handle& handle, const std::string& what) {
  if (!py::isinstance<py::array>(handle)) {
    throw Error(ErrorCategory::kInvalidInput,
                what + " must be a 2-D NumPy array, not a " + std::string(py::str(handle.get_type().attr("__name__"))));
  }
  py::array a = py::reinterpret_borrow<py::array>(handle);
  if (a.ndim() != 2) {
    throw Error(ErrorCategory::kInvalidInput,
                what + " must be a 2-D array (rows, columns), got " + std::to_string(a.ndim()) + " dimensions");
  }
  if (a.shape(0) == 0 || a.shape(1) == 0) throw Error(ErrorCategory::kInvalidInput, what + " is empty");
  const bool same_type = a.dtype().is(py::dtype::of<T>());
  const bool rows_contiguous = a.strides(1) == static_cast<py::ssize_t>(sizeof(T)) && a.strides(0) > 0 &&
                               a.strides(0) % static_cast<py::ssize_t>(sizeof(T)) == 0;
  if (!same_type || !rows_contiguous) {
    CheckValuesFit<T>(a, what);
    a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!a) throw py::error_already_set();
  }
  ArrayImage<T> out;
  out.view = ImageView<const T>(static_cast<const T*>(a.data()), static_cast<int>(a.shape(1)),
                                static_cast<int>(a.shape(0)), a.strides(0) / static_cast<py::ssize_t>(sizeof(T)));
  out.keep = std::move(a);
  return out;
}

template ArrayImage<std::uint8_t> ImageOf(const py::handle&, const std::string&);
template ArrayImage<std::uint16_t> ImageOf(const py::handle&, const std::string&);
template ArrayImage<float> ImageOf(const py::handle&, const std::string&);

py::array_t<double> MatrixOf(const Eigen::Matrix3d& m) {
  py::array_t<double> a({3, 3});
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a.mutable_at(r, c) = m(r, c);
  }
  return a;
}

Eigen::Matrix3d Matrix3Of(const py::handle& h, const std::string& what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3) {
    PyErr_Clear();
    throw Error(ErrorCategory::kInvalidInput, what + " must be a 3 x 3 matrix");
  }
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = a.at(r, c);
  }
  return m;
}

int PyProgress::Call(double fraction, const char* message, void* user) {
  auto* self = static_cast<PyProgress*>(user);
  py::gil_scoped_acquire gil;
  if (self->error_) return 0;
  try {
    const py::object answer = self->callback_(fraction, message);
    return answer.is_none() || PyObject_IsTrue(answer.ptr()) == 1 ? 1 : 0;
  } catch (py::error_already_set& e) {
    self->error_.emplace(std::move(e));
    return 0;
  }
}

void PyProgress::RaiseIfFailed() {
  if (!error_) return;
  py::error_already_set e = std::move(*error_);
  error_.reset();
  throw e;
}

}  // namespace satstereo::python
