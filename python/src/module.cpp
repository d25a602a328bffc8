// The extension module fieldline._core; the package fieldline (python/fieldline/__init__.py)
// re-exports it with a few conveniences.

#include "common.hpp"
#include "fieldline/version.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "fieldline: soccer field line detection and self-localization (C++ core)";
  fieldline::python::bind_detectors(m);
  fieldline::python::bind_truth(m);
  fieldline::python::bind_localization(m);
  fieldline::python::bind_bench(m);
  m.attr("__version__") = fieldline::kVersion;
}
