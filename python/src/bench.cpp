// Benchmark helper (fieldline._core._bench_cpp_detect): the C++ call the Python overhead is
// measured against (bench/python_overhead.py). Not part of the API.

#include <chrono>

#include "common.hpp"
#include "image_input.hpp"

namespace py = pybind11;

namespace fieldline::python {

void bind_bench(py::module_& m) {
  m.def(
      "_bench_cpp_detect",
      [](const py::object& detector, const py::array& image, const std::string& format, int runs) {
        RobustDetector& cpp = robust_detector_of(detector);
        const ImageView view = view_of(image, format);
        auto out = new_array<double>({runs < 0 ? 0 : runs});
        double* ns = out.mutable_data();
        {
          py::gil_scoped_release release;
          RobustResult result;
          for (int i = 0; i < runs; ++i) {
            const auto start = std::chrono::steady_clock::now();
            cpp.detect(view, result);
            ns[i] = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
          }
        }
        return out;
      },
      py::arg("detector"), py::arg("image"), py::arg("format"), py::arg("runs"),
      "Benchmark helper: times `runs` C++ RobustDetector::detect calls of the detector's own C++ object on "
      "the image (GIL released, one result reused), nanoseconds per call.");
}

}  // namespace fieldline::python
