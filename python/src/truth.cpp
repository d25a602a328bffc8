// The renderer, its ground truth and the scorer; image files (fieldline::io).

#include <cmath>
#include <string>

#include <pybind11/stl.h>

#include "common.hpp"
#include "config_bridge.hpp"
#include "fieldline/io/image_file.hpp"
#include "fieldline/truth/renderer.hpp"
#include "fieldline/truth/scoring.hpp"
#include "fieldline/truth/suite.hpp"
#include "image_input.hpp"

namespace py = pybind11;

namespace fieldline::python {

namespace {

RobotPose pose_of(const std::vector<double>& pose) {
  if (pose.size() != 3)
    throw std::invalid_argument("pose must be (x, y, theta), got " + std::to_string(pose.size()) + " values");
  return RobotPose{pose[0], pose[1], pose[2]};
}

py::tuple pose_tuple(const RobotPose& pose) { return py::make_tuple(pose.x, pose.y, pose.theta); }

py::list pieces(const std::vector<TruthPiece>& list) {
  py::list out;
  for (const TruthPiece& piece : list) {
    const auto n = static_cast<py::ssize_t>(piece.samples.size());
    auto samples = new_array<double>({n, 3});
    auto a = samples.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i) {
      const TruthSample& s = piece.samples[static_cast<std::size_t>(i)];
      a(i, 0) = s.u;
      a(i, 1) = s.v;
      a(i, 2) = s.half_width;
    }
    out.append(py::make_tuple(piece.line, samples));
  }
  return out;
}

std::vector<DetectedSegment> detected_segments(const py::array& segments) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(segments);
  if (!a) throw std::invalid_argument("segments must be a numeric N x 4 array");
  if (a.size() == 0) return {};
  if (a.ndim() != 2 || a.shape(1) != 4) throw std::invalid_argument("segments must be N x 4 (x0, y0, x1, y1)");
  std::vector<DetectedSegment> out(static_cast<std::size_t>(a.shape(0)));
  auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    out[static_cast<std::size_t>(i)] = DetectedSegment{r(i, 0), r(i, 1), r(i, 2), r(i, 3)};
  }
  return out;
}

py::dict score_dict(const Score& s) {
  py::dict d;
  d["precision"] = s.precision();
  d["recall"] = s.recall();
  d["f1"] = s.f1();
  d["endpoint_error"] = s.endpoint_error();
  d["fragmentation"] = s.fragmentation();
  d["detected_length"] = s.detected_length;
  d["correct_length"] = s.correct_length;
  d["truth_length"] = s.truth_length;
  d["covered_length"] = s.covered_length;
  d["segments"] = s.segments;
  d["matched_lines"] = s.matched_lines;
  d["matched_segments"] = s.matched_segments;
  return d;
}

py::tuple render_pair(const Scene& scene, bool colour, int supersampling, const GroundTruth& truth) {
  RenderOptions options;
  options.colour = colour;
  options.supersampling = supersampling;
  Image image;
  {
    py::gil_scoped_release release;
    image = render_scene(scene, options);
  }
  return py::make_tuple(to_array(image), truth);
}

}  // namespace

void bind_truth(py::module_& m) {
  py::class_<PinholeCamera>(m, "Camera",
                            "A pinhole camera (OpenCV's intrinsics and distortion) mounted on a robot: height in "
                            "metres, pitch (down), roll and yaw in radians.")
      .def(py::init([](int width, int height, double fx, double fy, double cx, double cy, double k1, double k2,
                       double p1, double p2, double k3, double mount_height, double x_offset, double y_offset,
                       double pitch, double roll, double yaw) {
             PinholeIntrinsics in{width, height, fx, fy, cx, cy, k1, k2, p1, p2, k3};
             CameraMount mount{mount_height, x_offset, y_offset, pitch, roll, yaw};
             return PinholeCamera(in, mount);
           }),
           py::kw_only(), py::arg("width") = 640, py::arg("height") = 480, py::arg("fx") = 500.0, py::arg("fy") = 500.0,
           py::arg("cx") = 319.5, py::arg("cy") = 239.5, py::arg("k1") = 0.0, py::arg("k2") = 0.0, py::arg("p1") = 0.0,
           py::arg("p2") = 0.0, py::arg("k3") = 0.0, py::arg("mount_height") = 0.7, py::arg("x_offset") = 0.0,
           py::arg("y_offset") = 0.0, py::arg("pitch") = 0.4, py::arg("roll") = 0.0, py::arg("yaw") = 0.0)
      .def_static("load", &load_camera_file, py::arg("path"),
                  "A pinhole camera YAML file (type: pinhole; data/cameras/msl_front.yaml), as the command reads it.")
      .def_property_readonly("width", &PinholeCamera::width)
      .def_property_readonly("height", &PinholeCamera::height)
      .def(
          "project",
          [](const PinholeCamera& c, const std::vector<double>& pose, double x, double y) -> py::object {
            const Projection p = c.project(pose_of(pose), FieldPoint{x, y});
            if (!p.visible) return py::none();
            return py::make_tuple(p.pixel.u, p.pixel.v);
          },
          py::arg("pose"), py::arg("x"), py::arg("y"), "Pixel (u, v) of a ground point, or None when not visible.")
      .def(
          "pixel_to_ground",
          [](const PinholeCamera& c, const std::vector<double>& pose, double u, double v) -> py::object {
            const auto g = c.pixel_to_ground(pose_of(pose), ImagePoint{u, v});
            if (!g) return py::none();
            return py::make_tuple(g->x, g->y);
          },
          py::arg("pose"), py::arg("u"), py::arg("v"), "Field point (x, y) a pixel sees, or None above the horizon.");

  py::class_<GroundTruth>(m, "GroundTruth", "A rendered scene's visible line pieces, in pixels.")
      .def_readonly("width", &GroundTruth::width)
      .def_readonly("height", &GroundTruth::height)
      .def_property_readonly("pose", [](const GroundTruth& t) { return pose_tuple(t.pose); })
      .def_property_readonly(
          "lines", [](const GroundTruth& t) { return pieces(t.lines); },
          "[(name, S x 3 array of u, v, half_width)] per visible piece of a painted line")
      .def_property_readonly(
          "limits", [](const GroundTruth& t) { return pieces(t.limits); }, "the carpet's edge")
      .def("visible_line_length", &GroundTruth::visible_line_length, py::arg("min_width_px") = 2.0);

  m.def("field_presets", &field_preset_names, "Names of the field presets (msl, msl18x12, spl, kidsize).");
  m.def("looks", [] {
    std::vector<std::string> names;
    for (Look look : all_looks()) names.emplace_back(look_name(look));
    return names;
  });

  m.def(
      "render",
      [](const std::vector<double>& pose, const std::string& look, std::uint64_t seed, const std::string& field,
         const PinholeCamera* camera, bool colour, int supersampling) {
        const PinholeCamera cam = camera ? *camera : PinholeCamera(PinholeIntrinsics{}, CameraMount{});
        const Scene scene = make_scene(field_preset(field), cam, pose_of(pose), look_from_name(look), seed);
        return render_pair(scene, colour, supersampling, ground_truth(scene));
      },
      py::arg("pose"), py::kw_only(), py::arg("look") = "clean", py::arg("seed") = 0, py::arg("field") = "msl",
      py::arg("camera") = nullptr, py::arg("colour") = true, py::arg("supersampling") = 2,
      "Renders the field seen from pose (x, y, theta) -> (image uint8 array, GroundTruth). look: clean, noisy, "
      "hard, dim, sun; the default camera is fieldline.Camera().");
  m.def(
      "random_scene",
      [](const std::string& look, std::uint64_t seed, const std::string& field, const PinholeCamera* camera,
         double min_visible_line_px, bool colour) {
        const PinholeCamera cam = camera ? *camera : PinholeCamera(PinholeIntrinsics{}, CameraMount{});
        const SuiteScene s = random_scene(field_preset(field), cam, look_from_name(look), seed, min_visible_line_px);
        return render_pair(s.scene, colour, 2, s.truth);
      },
      py::arg("look") = "clean", py::arg("seed") = 0, py::kw_only(), py::arg("field") = "msl",
      py::arg("camera") = nullptr, py::arg("min_visible_line_px") = 300.0, py::arg("colour") = true,
      "A random pose with at least min_visible_line_px of line in view (as the evaluation suites draw them) "
      "-> (image, GroundTruth).");

  m.def(
      "score",
      [](const GroundTruth& truth, const py::array& segments, double margin_px, double angle_tolerance_deg,
         double min_width_px, double sample_step_px) {
        const ScoreParams params{margin_px, angle_tolerance_deg, min_width_px, sample_step_px};
        return score_dict(score_segments(truth, detected_segments(segments), params));
      },
      py::arg("truth"), py::arg("segments"), py::kw_only(), py::arg("margin_px") = 3.0,
      py::arg("angle_tolerance_deg") = 15.0, py::arg("min_width_px") = 2.0, py::arg("sample_step_px") = 1.0,
      "Scores N x 4 segments against a rendered scene's truth, by length: {precision, recall, f1, "
      "endpoint_error, fragmentation, ...lengths and counts}.");
  m.def(
      "score_against_mask",
      [](const py::array& mask, int line_value, const py::array& segments, double margin_px, double angle_tolerance_deg,
         double min_width_px) {
        const MaskTruth truth = mask_truth(view_of(mask, "grey"), line_value);
        ScoreParams params;
        params.margin_px = margin_px;
        params.angle_tolerance_deg = angle_tolerance_deg;
        params.min_width_px = min_width_px;
        return score_dict(score_against_mask(truth, detected_segments(segments), params));
      },
      py::arg("mask"), py::arg("line_value"), py::arg("segments"), py::kw_only(), py::arg("margin_px") = 3.0,
      py::arg("angle_tolerance_deg") = 15.0, py::arg("min_width_px") = 2.0,
      "Scores segments against a per-pixel label mask (TORSO-21 format: line_value marks lines, 0 outside the field).");

  m.def(
      "read_image",
      [](const std::string& path) {
        Image image;
        try {
          image = io::read_image(path);
        } catch (const io::ImageFileError& error) {
          throw std::invalid_argument(path + ": " + error.what());
        }
        return to_array(image);
      },
      py::arg("path"),
      "Reads a PNG, JPEG, PGM or PPM file as the command does: H x W (grey) or H x W x 3 (rgb) uint8.");
}

}  // namespace fieldline::python
