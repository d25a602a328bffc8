#pragma once
// Shared by the bindings' files: the module's parts and small conversions.

#include <cstdint>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "fieldline/robust_detector.hpp"

namespace fieldline::python {

void bind_detectors(pybind11::module_& m);
void bind_truth(pybind11::module_& m);
void bind_localization(pybind11::module_& m);
void bind_bench(pybind11::module_& m);

/// The C++ detector inside a fieldline.RobustDetector (for the benchmark helper).
RobustDetector& robust_detector_of(const pybind11::object& detector);

/// A new C-contiguous array of `shape`.
template <typename T>
pybind11::array_t<T> new_array(std::vector<pybind11::ssize_t> shape) {
  return pybind11::array_t<T>(std::move(shape));
}

}  // namespace fieldline::python
