// satstereo's Python module: the library's stages on NumPy arrays and files. The pure-Python
// package (python/satstereo/__init__.py) re-exports it with the option classes and the Dask engine.

#include "bindings.h"
#include "satstereo/core/version.h"

PYBIND11_MODULE(_satstereo, m) {
  namespace py = pybind11;
  m.doc() = "satstereo: DSMs and label maps from incidental satellite images with RPCs (classical methods).";
  m.attr("__version__") = satstereo::LibraryVersion();
  satstereo::python::BindErrors(m);
  satstereo::python::BindOptions(m);
  satstereo::python::BindRpc(m);
  satstereo::python::BindRectify(m);
  satstereo::python::BindMatch(m);
  satstereo::python::BindMvs(m);
  satstereo::python::BindEval(m);
  satstereo::python::BindPipeline(m);
}
