// The library's Error as a Python exception hierarchy: satstereo.Error with `category` (the stable
// name) and `exit_code` (the CLI's), one subclass per category, each also a subclass of the built-in
// exception a Python user would catch for it (ValueError, OSError, MemoryError, ...).

#include <array>
#include <string>

#include "bindings.h"

namespace satstereo::python {

namespace {

struct CategoryClass {
  ErrorCategory category;
  const char* name;
  PyObject* builtin;  // the second base, or null
  const char* doc;
};

PyObject* g_classes[8] = {};

}  // namespace

void BindErrors(py::module_& m) {
  py::object base = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("satstereo.Error",
                                "Anything a user or a file can cause. `category` names the kind of problem "
                                "(\"invalid input\", \"I/O\", ...) and `exit_code` is the CLI's code for it.",
                                PyExc_Exception, nullptr));
  base.attr("category") = py::none();
  base.attr("exit_code") = 1;
  m.attr("Error") = base;
  const CategoryClass classes[] = {
      {ErrorCategory::kInvalidInput, "InvalidInputError", PyExc_ValueError,
       "A bad option value, an unreadable format, an absurd size, a NaN where a number is needed."},
      {ErrorCategory::kMissingRpc, "MissingRpcError", nullptr, "The image has no RPC, or an incomplete one."},
      {ErrorCategory::kDegenerateGeometry, "DegenerateGeometryError", nullptr,
       "The same image twice, no baseline, a singular fit."},
      {ErrorCategory::kNoOverlap, "NoOverlapError", nullptr, "An AOI outside the image, images that do not overlap."},
      {ErrorCategory::kNumericalFailure, "NumericalFailureError", PyExc_ArithmeticError,
       "An iteration did not converge or a solve failed."},
      {ErrorCategory::kIo, "IoError", PyExc_OSError,
       "A missing file, an unwritable folder, a truncated or corrupt file, a full disk."},
      {ErrorCategory::kOutOfMemoryBudget, "OutOfMemoryBudgetError", PyExc_MemoryError,
       "The work does not fit in the memory budget."},
      {ErrorCategory::kCancelled, "CancelledError", nullptr, "The progress callback returned False."}};
  for (const CategoryClass& c : classes) {
    py::tuple bases = c.builtin != nullptr ? py::make_tuple(base, py::handle(c.builtin)) : py::make_tuple(base);
    const std::string qualified = std::string("satstereo.") + c.name;
    py::object cls =
        py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(qualified.c_str(), c.doc, bases.ptr(), nullptr));
    if (!cls) throw py::error_already_set();
    cls.attr("category") = EnumName(c.category);
    cls.attr("exit_code") = ExitCodeFor(c.category);
    m.attr(c.name) = cls;
    g_classes[static_cast<int>(c.category)] = cls.release().ptr();  // the module keeps a reference too
  }
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(g_classes[static_cast<int>(e.category())], e.what());
    }
  });
}

}  // namespace satstereo::python
