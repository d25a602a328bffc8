// The two detectors: numpy arrays in (a view, no copy), the GIL released during detection, results
// as numpy arrays. Parameters from a dict or a YAML file, through the command's loader.

#include <memory>
#include <optional>
#include <string>

#include <pybind11/stl.h>

#include "common.hpp"
#include "config_bridge.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "image_input.hpp"

namespace py = pybind11;

namespace fieldline::python {

namespace {

/// None: the defaults; a dict: as JSON text (valid YAML, so the loader's validation and messages
/// apply, with "params" as the source); a str or os.PathLike: a YAML file, read with Python's
/// open() (FileNotFoundError etc.) and named in the messages as the command names it.
DetectorParams parse_params(const py::object& params) {
  if (params.is_none()) return {};
  if (py::isinstance<py::dict>(params)) {
    const std::string text = py::module_::import("json").attr("dumps")(params).cast<std::string>();
    return params_from_yaml(text, "params");
  }
  const py::module_ os = py::module_::import("os");
  if (py::isinstance<py::str>(params) || py::isinstance(params, os.attr("PathLike"))) {
    const std::string path = os.attr("fspath")(params).cast<std::string>();
    const py::object file = py::module_::import("builtins").attr("open")(path, "r", py::arg("encoding") = "utf-8");
    const std::string text = file.attr("read")().cast<std::string>();
    file.attr("close")();
    return params_from_yaml(text, path);
  }
  throw py::type_error("params must be None, a dict or the path of a YAML file, got " +
                       std::string(py::str(params.get_type().attr("__name__"))));
}

/// Python's json.loads of the loader's JSON: the effective parameters as a dict.
py::dict params_dict(const DetectorParams& params) {
  return py::module_::import("json").attr("loads")(params_to_json_text(params)).cast<py::dict>();
}

/// The `format` argument: None or a name ("" infers from the shape).
std::string format_arg(const py::object& format) {
  if (format.is_none()) return {};
  if (!py::isinstance<py::str>(format)) throw py::type_error("format must be None or 'grey', 'rgb', 'bgr', 'yuyv'");
  return format.cast<std::string>();
}

/// A detector object must not run in two threads at once (its buffers are shared); the flag is
/// only read and written with the GIL held, so it needs no atomics.
class BusyGuard {
 public:
  BusyGuard(bool& busy, const char* name) : busy_(busy) {
    if (busy_) {
      throw std::runtime_error(std::string(name) + ".detect is running in another thread; use one detector per thread");
    }
    busy_ = true;
  }
  ~BusyGuard() { busy_ = false; }
  BusyGuard(const BusyGuard&) = delete;
  BusyGuard& operator=(const BusyGuard&) = delete;

 private:
  bool& busy_;
};

py::dict timing_dict(std::initializer_list<std::pair<const char*, double>> items) {
  py::dict d;
  for (const auto& item : items) d[item.first] = item.second;
  return d;
}

// ---- Robust mode --------------------------------------------------------------------------

struct RobustOutput {
  int width = 0, height = 0, trigger = 0;
  py::array_t<float> segments, widths, confidences, field_boundary, candidates, candidate_widths, candidate_directions,
      rejected_points;
  py::array_t<std::int32_t> supports, candidate_contrasts;
  py::array_t<std::uint8_t> rejected_reasons;
  py::dict rejected, timing_us, stage_us;
};

RobustOutput robust_output(const RobustResult& r) {
  RobustOutput o;
  o.width = r.width;
  o.height = r.height;
  o.trigger = r.trigger;
  const auto n = static_cast<py::ssize_t>(r.segments.size());
  o.segments = new_array<float>({n, 4});
  o.widths = new_array<float>({n});
  o.confidences = new_array<float>({n});
  o.supports = new_array<std::int32_t>({n});
  {
    auto s = o.segments.mutable_unchecked<2>();
    auto w = o.widths.mutable_unchecked<1>();
    auto c = o.confidences.mutable_unchecked<1>();
    auto k = o.supports.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) {
      const RobustSegment& seg = r.segments[static_cast<std::size_t>(i)];
      s(i, 0) = static_cast<float>(seg.start.x);
      s(i, 1) = static_cast<float>(seg.start.y);
      s(i, 2) = static_cast<float>(seg.end.x);
      s(i, 3) = static_cast<float>(seg.end.y);
      w(i) = static_cast<float>(seg.width);
      c(i) = static_cast<float>(seg.confidence);
      k(i) = seg.support;
    }
  }
  const auto b = static_cast<py::ssize_t>(r.field_boundary.size());
  o.field_boundary = new_array<float>({b, 2});
  {
    auto f = o.field_boundary.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < b; ++i) {
      f(i, 0) = static_cast<float>(r.field_boundary[static_cast<std::size_t>(i)].x);
      f(i, 1) = static_cast<float>(r.field_boundary[static_cast<std::size_t>(i)].y);
    }
  }
  const auto k = static_cast<py::ssize_t>(r.candidates.size());
  o.candidates = new_array<float>({k, 2});
  o.candidate_widths = new_array<float>({k});
  o.candidate_directions = new_array<float>({k, 2});
  o.candidate_contrasts = new_array<std::int32_t>({k});
  {
    auto p = o.candidates.mutable_unchecked<2>();
    auto w = o.candidate_widths.mutable_unchecked<1>();
    auto d = o.candidate_directions.mutable_unchecked<2>();
    auto c = o.candidate_contrasts.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < k; ++i) {
      const LineCandidate& cand = r.candidates[static_cast<std::size_t>(i)];
      p(i, 0) = static_cast<float>(cand.at.x);
      p(i, 1) = static_cast<float>(cand.at.y);
      w(i) = static_cast<float>(cand.width);
      d(i, 0) = static_cast<float>(cand.dx);
      d(i, 1) = static_cast<float>(cand.dy);
      c(i) = cand.contrast;
    }
  }
  const auto j = static_cast<py::ssize_t>(r.rejected.size());
  o.rejected_points = new_array<float>({j, 2});
  o.rejected_reasons = new_array<std::uint8_t>({j});
  int counts[8] = {};
  {
    auto p = o.rejected_points.mutable_unchecked<2>();
    auto q = o.rejected_reasons.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < j; ++i) {
      const RejectedCandidate& rej = r.rejected[static_cast<std::size_t>(i)];
      p(i, 0) = static_cast<float>(rej.at.x);
      p(i, 1) = static_cast<float>(rej.at.y);
      q(i) = static_cast<std::uint8_t>(rej.reason);
      ++counts[static_cast<int>(rej.reason) & 7];
    }
  }
  for (int reason = 0; reason < 8; ++reason) {
    if (counts[reason] > 0) o.rejected[reject_reason_name(static_cast<RejectReason>(reason))] = counts[reason];
  }
  o.timing_us = timing_dict({{"scan", r.timing.scan_us},
                             {"candidates", r.timing.candidates_us},
                             {"grouping", r.timing.grouping_us},
                             {"features", r.timing.features_us},
                             {"total", r.timing.total_us}});
  for (std::size_t stage = 0; stage < kRobustStageCount; ++stage)
    o.stage_us[robust_stage_name(static_cast<RobustStage>(stage))] = r.timing.stage_us[stage];
  return o;
}

// The widest painted line of the leagues (MSL's 0.125 m), as the command's --camera uses it.
constexpr double kLineWidthMetres = 0.125;

class PyRobustDetector {
 public:
  PyRobustDetector(const py::object& params, const py::object& camera)
      : params_(parse_params(params)), detector_(std::make_unique<RobustDetector>(params_.robust)) {
    if (camera.is_none()) return;
    if (py::isinstance<PinholeCamera>(camera)) {
      camera_ = camera.cast<PinholeCamera>();
    } else {
      camera_ = load_camera_file(py::module_::import("os").attr("fspath")(camera).cast<std::string>());
    }
  }

  RobustOutput detect(const py::array& image, const py::object& format) {
    BusyGuard guard(busy_, "RobustDetector");
    const ImageView view = view_of(image, format_arg(format));  // `image` (a reference we hold) keeps the pixels alive
    if (camera_ && (view.width != width_ || view.height != height_)) {
      // As the command's --camera: the expected stripe width per row, for this image size.
      RobustParams params = params_.robust;
      if (view.width >= 2 && view.height >= 2) {
        params.stripes.max_width_by_row =
            expected_stripe_widths(camera_->resized(view.width, view.height), kLineWidthMetres);
      }
      detector_ = std::make_unique<RobustDetector>(params);
      width_ = view.width;
      height_ = view.height;
    }
    {
      py::gil_scoped_release release;
      detector_->detect(view, result_);
    }
    return robust_output(result_);
  }

  py::dict params() const { return params_dict(params_); }
  RobustDetector& detector() { return *detector_; }

 private:
  DetectorParams params_;
  std::unique_ptr<RobustDetector> detector_;
  std::optional<PinholeCamera> camera_;
  int width_ = -1, height_ = -1;
  RobustResult result_;
  bool busy_ = false;
};

// ---- Paper mode ---------------------------------------------------------------------------

struct PaperOutput {
  int width = 0, height = 0, grid_columns = 0, grid_rows = 0, search_points = 0;
  py::tuple origin;
  py::array_t<std::int32_t> points, segments, counts, transitions, ray_endpoints;
  py::dict timing_us;
};

py::array_t<std::int32_t> scan_points(const std::vector<ScanPoint>& points) {
  const auto n = static_cast<py::ssize_t>(points.size());
  auto out = new_array<std::int32_t>({n, 3});
  auto a = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const ScanPoint& p = points[static_cast<std::size_t>(i)];
    a(i, 0) = p.x;
    a(i, 1) = p.y;
    a(i, 2) = p.ray;
  }
  return out;
}

PaperOutput paper_output(const PaperResult& r) {
  PaperOutput o;
  o.width = r.width;
  o.height = r.height;
  o.grid_columns = r.grid_columns;
  o.grid_rows = r.grid_rows;
  o.search_points = r.search_points;
  o.origin = py::make_tuple(r.origin.x, r.origin.y);
  o.points = scan_points(r.points);
  o.transitions = scan_points(r.transitions);
  const auto n = static_cast<py::ssize_t>(r.segments.size());
  o.segments = new_array<std::int32_t>({n, 4});
  o.counts = new_array<std::int32_t>({n});
  {
    auto s = o.segments.mutable_unchecked<2>();
    auto c = o.counts.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) {
      const Segment& seg = r.segments[static_cast<std::size_t>(i)];
      s(i, 0) = seg.start.x;
      s(i, 1) = seg.start.y;
      s(i, 2) = seg.end.x;
      s(i, 3) = seg.end.y;
      c(i) = seg.count;
    }
  }
  const auto e = static_cast<py::ssize_t>(r.ray_endpoints.size());
  o.ray_endpoints = new_array<std::int32_t>({e, 2});
  {
    auto a = o.ray_endpoints.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < e; ++i) {
      a(i, 0) = r.ray_endpoints[static_cast<std::size_t>(i)].x;
      a(i, 1) = r.ray_endpoints[static_cast<std::size_t>(i)].y;
    }
  }
  o.timing_us = timing_dict({{"scan", r.timing.scan_us},
                             {"select", r.timing.select_us},
                             {"collinear", r.timing.collinear_us},
                             {"total", r.timing.total_us}});
  return o;
}

class PyPaperDetector {
 public:
  explicit PyPaperDetector(const py::object& params) : params_(parse_params(params)), detector_(params_.paper) {}

  PaperOutput detect(const py::array& image, const py::object& format) {
    BusyGuard guard(busy_, "PaperDetector");
    const ImageView view = view_of(image, format_arg(format));
    if (view.format == PixelFormat::yuyv8) {
      throw std::invalid_argument("paper mode reads grey, rgb or bgr images, not yuyv");
    }
    {
      py::gil_scoped_release release;
      detector_.detect(view, result_);
    }
    return paper_output(result_);
  }

  py::dict params() const { return params_dict(params_); }

 private:
  DetectorParams params_;
  PaperDetector detector_;
  PaperResult result_;
  bool busy_ = false;
};

}  // namespace

void bind_detectors(py::module_& m) {
  py::class_<RobustOutput> robust_result(m, "RobustResult", "Robust mode's result for one frame (numpy arrays).");
  robust_result.def_readonly("width", &RobustOutput::width)
      .def_readonly("height", &RobustOutput::height)
      .def_readonly("trigger", &RobustOutput::trigger, "this frame's adaptive trigger (grey levels)")
      .def_readonly("segments", &RobustOutput::segments,
                    "N x 4 float32: x0, y0, x1, y1 of each centre line, by support")
      .def_readonly("widths", &RobustOutput::widths, "N float32: median stripe width, pixels")
      .def_readonly("supports", &RobustOutput::supports, "N int32: candidates on each segment")
      .def_readonly("confidences", &RobustOutput::confidences, "N float32 in [0, 1]")
      .def_readonly("field_boundary", &RobustOutput::field_boundary,
                    "M x 2 float32 polyline, left to right (empty for grey input)")
      .def_readonly("candidates", &RobustOutput::candidates, "K x 2 float32: accepted line candidates (stripe centres)")
      .def_readonly("candidate_widths", &RobustOutput::candidate_widths, "K float32, pixels")
      .def_readonly("candidate_directions", &RobustOutput::candidate_directions, "K x 2 float32 unit line directions")
      .def_readonly("candidate_contrasts", &RobustOutput::candidate_contrasts, "K int32")
      .def_readonly("rejected_points", &RobustOutput::rejected_points, "J x 2 float32: rejected candidates")
      .def_readonly("rejected_reasons", &RobustOutput::rejected_reasons, "J uint8: index into fieldline.REJECT_REASONS")
      .def_readonly("rejected", &RobustOutput::rejected, "{reason: count}")
      .def_readonly("timing_us", &RobustOutput::timing_us,
                    "{scan, candidates, grouping, features, total} in microseconds (as the command's --json)")
      .def_readonly("stage_us", &RobustOutput::stage_us,
                    "microseconds of each stage of RobustDetector::detect, by name, in the order they run "
                    "(read_columns, field_boundary, ... features)")
      .def("__repr__", [](const RobustOutput& o) {
        return "<fieldline.RobustResult " + std::to_string(o.width) + "x" + std::to_string(o.height) + ", " +
               std::to_string(o.segments.shape(0)) + " segments, trigger " + std::to_string(o.trigger) + ">";
      });

  py::list reasons;
  for (int reason = 0; reason <= static_cast<int>(RejectReason::light_band); ++reason) {
    reasons.append(reject_reason_name(static_cast<RejectReason>(reason)));
  }
  m.attr("REJECT_REASONS") = py::tuple(reasons);

  py::class_<PyRobustDetector>(m, "RobustDetector",
                               "Robust mode (the default). Reuse one object per camera stream: its buffers are kept "
                               "across frames. Not usable from two threads at once (use one per thread).")
      .def(py::init<const py::object&, const py::object&>(), py::arg("params") = py::none(), py::kw_only(),
           py::arg("camera") = py::none(),
           "params: None (defaults), a dict mirroring the YAML config's sections "
           "({'stripes': {'noise_factor': 3}}), or the path of a YAML file. Raises ValueError with the "
           "command's message for unknown keys, wrong types and out-of-range values. camera: None, a "
           "fieldline.Camera or the path of a camera YAML file (as the command's --camera): the expected "
           "line width per image row then comes from the camera, rescaled to each image's size.")
      .def("detect", &PyRobustDetector::detect, py::arg("image"), py::arg("format") = py::none(),
           "image: uint8 numpy array, H x W (grey), H x W x 3 ('rgb' by default, or 'bgr') or H x W x 2 ('yuyv'). "
           "Read in place, never copied: channels and pixels must be packed, rows may have any stride of at "
           "least a row (a crop); otherwise ValueError (use numpy.ascontiguousarray). The GIL is released "
           "while detecting.")
      .def_property_readonly("params", &PyRobustDetector::params, "the effective parameters as a dict");

  py::class_<PaperOutput>(m, "PaperResult", "The paper mode's result for one frame (numpy arrays).")
      .def_readonly("width", &PaperOutput::width)
      .def_readonly("height", &PaperOutput::height)
      .def_readonly("origin", &PaperOutput::origin, "(x, y) where the rays start")
      .def_readonly("ray_endpoints", &PaperOutput::ray_endpoints, "R x 2 int32, in ray order")
      .def_readonly("transitions", &PaperOutput::transitions, "T x 3 int32: x, y, ray of every transition")
      .def_readonly("points", &PaperOutput::points, "P x 3 int32: x, y, ray of the kept points, sorted by y then x")
      .def_readonly("grid_columns", &PaperOutput::grid_columns)
      .def_readonly("grid_rows", &PaperOutput::grid_rows)
      .def_readonly("search_points", &PaperOutput::search_points, "kept points that entered the triple search")
      .def_readonly("segments", &PaperOutput::segments, "N x 4 int32: x0, y0, x1, y1, ranked (highest counter first)")
      .def_readonly("counts", &PaperOutput::counts, "N int32: each segment's counter")
      .def_readonly("timing_us", &PaperOutput::timing_us, "{scan, select, collinear, total} in microseconds")
      .def("__repr__", [](const PaperOutput& o) {
        return "<fieldline.PaperResult " + std::to_string(o.width) + "x" + std::to_string(o.height) + ", " +
               std::to_string(o.segments.shape(0)) + " segments, " + std::to_string(o.points.shape(0)) + " points>";
      });

  py::class_<PyPaperDetector>(m, "PaperDetector",
                              "The paper's method (Ribeiro & Lopes), exactly. Same params and threading rules as "
                              "RobustDetector; reads grey, rgb or bgr.")
      .def(py::init<const py::object&>(), py::arg("params") = py::none())
      .def("detect", &PyPaperDetector::detect, py::arg("image"), py::arg("format") = py::none())
      .def_property_readonly("params", &PyPaperDetector::params);

  m.def(
      "params_mode", [](const py::object& params) { return parse_params(params).paper_mode ? "paper" : "robust"; },
      py::arg("params"), "The `mode` the params select ('robust' unless they say 'paper'); validates them.");
  m.def(
      "_input_view",
      [](const py::array& image, const py::object& format) {
        const ImageView v = view_of(image, format_arg(format));
        return py::make_tuple(reinterpret_cast<std::uintptr_t>(v.data), v.width, v.height, v.stride,
                              format_name(v.format));
      },
      py::arg("image"), py::arg("format") = py::none(),
      "Test helper: (address, width, height, stride, format) of the view detect() reads.");
}

RobustDetector& robust_detector_of(const py::object& detector) { return detector.cast<PyRobustDetector&>().detector(); }

}  // namespace fieldline::python
