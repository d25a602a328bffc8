// Localization: ground observations, single-frame refinement, global search, the tracker.
// Observations are N x 2 float arrays of robot-frame points (metres, x forward, y left) with a
// sigma per point (a scalar or N values).

#include <memory>
#include <string>

#include <pybind11/stl.h>

#include "common.hpp"
#include "fieldline/localization/distance_map.hpp"
#include "fieldline/localization/global_search.hpp"
#include "fieldline/localization/observations.hpp"
#include "fieldline/localization/pose_refinement.hpp"
#include "fieldline/localization/tracker.hpp"
#include "fieldline/truth/ground_points.hpp"

namespace py = pybind11;

namespace fieldline::python {

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

RobotPose pose_of(const std::vector<double>& pose) {
  if (pose.size() != 3)
    throw std::invalid_argument("pose must be (x, y, theta), got " + std::to_string(pose.size()) + " values");
  return RobotPose{pose[0], pose[1], pose[2]};
}

py::tuple pose_tuple(const RobotPose& pose) { return py::make_tuple(pose.x, pose.y, pose.theta); }

DoubleArray matrix(const PoseCovariance& c) {
  auto out = new_array<double>({3, 3});
  auto a = out.mutable_unchecked<2>();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a(i, j) = c[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  return out;
}

PoseCovariance covariance_of(const py::object& value, const PoseCovariance& fallback) {
  if (value.is_none()) return fallback;
  const DoubleArray a = DoubleArray::ensure(value);
  if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
    throw std::invalid_argument("covariance must be 3 x 3");
  PoseCovariance c{};
  auto r = a.unchecked<2>();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = r(i, j);
  return c;
}

PoseCovariance diagonal(double position_sigma, double heading_sigma) {
  PoseCovariance c{};
  c[0][0] = c[1][1] = position_sigma * position_sigma;
  c[2][2] = heading_sigma * heading_sigma;
  return c;
}

std::vector<GroundObservation> observations_of(const py::array& points, const py::object& sigma) {
  const DoubleArray p = DoubleArray::ensure(points);
  if (!p) throw std::invalid_argument("points must be a numeric N x 2 array");
  if (p.size() == 0) return {};
  if (p.ndim() != 2 || p.shape(1) != 2) throw std::invalid_argument("points must be N x 2 (x forward, y left, metres)");
  const auto n = p.shape(0);
  std::vector<GroundObservation> out(static_cast<std::size_t>(n));
  auto r = p.unchecked<2>();
  const DoubleArray sigmas = DoubleArray::ensure(sigma);
  if (!sigmas || sigmas.ndim() > 1 || (sigmas.ndim() == 1 && sigmas.shape(0) != n)) {
    throw std::invalid_argument("sigma must be a number or N values");
  }
  const bool scalar = sigmas.ndim() == 0;
  for (py::ssize_t i = 0; i < n; ++i) {
    GroundObservation& o = out[static_cast<std::size_t>(i)];
    o.point = FieldPoint{r(i, 0), r(i, 1)};
    o.sigma = scalar ? sigmas.data()[0] : sigmas.data()[i];
    if (!(o.sigma > 0)) throw std::invalid_argument("sigma must be positive");
  }
  return out;
}

py::dict estimate_dict(const PoseEstimate& e) {
  py::dict d;
  d["pose"] = pose_tuple(e.pose);
  d["covariance"] = matrix(e.covariance);
  d["quality"] = e.quality;
  d["observations"] = e.observations;
  d["inliers"] = e.inliers;
  d["iterations"] = e.iterations;
  d["updated"] = e.updated;
  return d;
}

FieldSide side_of(const std::string& side) {
  if (side == "any") return FieldSide::any;
  if (side == "own_half") return FieldSide::own_half;
  if (side == "opponent_half") return FieldSide::opponent_half;
  throw std::invalid_argument("side must be 'any', 'own_half' or 'opponent_half', got '" + side + "'");
}

/// The distance map, the refiner and a global localizer, owned together (the latter two keep
/// references to the former).
class Localizer {
 public:
  Localizer(const std::string& field, double resolution, const std::string& side)
      : map_(field_preset(field), DistanceMapParams{resolution, 1.0}),
        refiner_(map_),
        global_(refiner_, global_params(side)) {}

  py::dict refine(const py::array& points, const std::vector<double>& start, const py::object& sigma) const {
    const auto obs = observations_of(points, sigma);
    PoseEstimate e;
    {
      py::gil_scoped_release release;
      e = refiner_.refine(obs, pose_of(start));
    }
    return estimate_dict(e);
  }

  py::list search(const py::array& points, const py::object& sigma) {
    const auto obs = observations_of(points, sigma);
    {
      py::gil_scoped_release release;
      global_.search(obs, hypotheses_);
    }
    py::list out;
    for (const PoseHypothesis& h : hypotheses_) {
      py::dict d = estimate_dict(h.estimate);
      d["weight"] = h.weight;
      out.append(d);
    }
    return out;
  }

  double quality(const py::array& points, const std::vector<double>& pose, const py::object& sigma) const {
    return refiner_.quality(observations_of(points, sigma), pose_of(pose));
  }

  double distance(double x, double y) const { return map_.distance(x, y); }

 private:
  static GlobalSearchParams global_params(const std::string& side) {
    GlobalSearchParams p;
    p.side = side_of(side);
    return p;
  }

  FieldDistanceMap map_;
  PoseRefiner refiner_;
  GlobalLocalizer global_;
  std::vector<PoseHypothesis> hypotheses_;
};

class Tracker {
 public:
  Tracker(const std::string& field, const std::string& side)
      : map_(field_preset(field)), refiner_(map_), tracker_(refiner_, tracker_params(side)) {}

  void reset(const std::vector<double>& pose, const py::object& covariance, double time) {
    tracker_.reset(pose_of(pose), covariance_of(covariance, diagonal(0.2, 0.1)), time);
  }
  void reset_global(double time) { tracker_.reset_global(time); }
  void add_odometry(double time, double dx, double dy, double dtheta) {
    tracker_.add_odometry(time, Odometry{dx, dy, dtheta});
  }

  py::dict add_observations(double time, const py::array& points, const py::object& sigma) {
    const auto obs = observations_of(points, sigma);
    TrackerUpdate u;
    {
      py::gil_scoped_release release;
      u = tracker_.add_observations(time, obs);
    }
    py::dict d;
    d["time"] = u.time;
    d["status"] = tracker_status_name(u.status);
    d["pose"] = pose_tuple(u.pose);
    d["covariance"] = matrix(u.covariance);
    d["quality"] = u.quality;
    d["observations"] = u.observations;
    d["hypotheses"] = u.hypotheses;
    d["global_search"] = u.global_search;
    d["timing_us"] = py::dict(py::arg("predict") = u.timing.predict_us, py::arg("update") = u.timing.update_us,
                              py::arg("global") = u.timing.global_us, py::arg("total") = u.timing.total_us);
    return d;
  }

  py::dict current() const {
    const TrackedHypothesis h = tracker_.current();
    py::dict d;
    d["pose"] = pose_tuple(h.pose);
    d["covariance"] = matrix(h.covariance);
    d["weight"] = h.weight;
    d["quality"] = h.quality;
    return d;
  }

  int hypotheses() const { return static_cast<int>(tracker_.hypotheses().size()); }

 private:
  static TrackerParams tracker_params(const std::string& side) {
    TrackerParams p;
    p.global.side = side_of(side);
    return p;
  }

  FieldDistanceMap map_;
  PoseRefiner refiner_;
  PoseTracker tracker_;
};

}  // namespace

void bind_localization(py::module_& m) {
  py::class_<Localizer>(m, "Localizer",
                        "Single-frame localization on a field preset: refine() from a start pose, search() from "
                        "nothing (global). Builds the field's distance map once (tens of milliseconds).")
      .def(py::init<const std::string&, double, const std::string&>(), py::arg("field") = "msl", py::kw_only(),
           py::arg("resolution") = 0.02, py::arg("side") = "any")
      .def("refine", &Localizer::refine, py::arg("points"), py::arg("start"), py::arg("sigma") = 0.05,
           "points: N x 2 robot-frame ground points (metres); start: (x, y, theta) -> {pose, covariance, quality, ...}")
      .def("search", &Localizer::search, py::arg("points"), py::arg("sigma") = 0.05,
           "Global search -> hypotheses best first, [{pose, covariance, quality, weight, ...}]; without a side "
           "prior every pose comes with its mirror image (-x, -y, theta + pi).")
      .def("quality", &Localizer::quality, py::arg("points"), py::arg("pose"), py::arg("sigma") = 0.05)
      .def("distance", &Localizer::distance, py::arg("x"), py::arg("y"),
           "metres from (x, y) to the nearest line centre");

  py::class_<Tracker>(m, "PoseTracker",
                      "Frame-to-frame tracking (a bank of EKFs, odometry, global search when lost). Times in seconds.")
      .def(py::init<const std::string&, const std::string&>(), py::arg("field") = "msl", py::kw_only(),
           py::arg("side") = "any")
      .def("reset", &Tracker::reset, py::arg("pose"), py::arg("covariance") = py::none(), py::arg("time") = 0.0,
           "Start from a known pose (covariance 3 x 3; default sigmas 0.2 m, 0.1 rad).")
      .def("reset_global", &Tracker::reset_global, py::arg("time") = 0.0)
      .def("add_odometry", &Tracker::add_odometry, py::arg("time"), py::arg("dx"), py::arg("dy"), py::arg("dtheta"),
           "Motion since the previous call, in the robot frame at its start.")
      .def("add_observations", &Tracker::add_observations, py::arg("time"), py::arg("points"), py::arg("sigma") = 0.05,
           "-> {status, pose, covariance, quality, observations, hypotheses, global_search, timing_us}")
      .def("current", &Tracker::current)
      .def_property_readonly("hypotheses", &Tracker::hypotheses);

  m.def(
      "ground_observations",
      [](const py::array& segments, const PinholeCamera& camera, double sample_spacing_px) {
        const DoubleArray s = DoubleArray::ensure(segments);
        if (!s) throw std::invalid_argument("segments must be a numeric N x 4 array");
        std::vector<ImageSegment> image_segments;
        if (s.size() > 0) {
          if (s.ndim() != 2 || s.shape(1) != 4) throw std::invalid_argument("segments must be N x 4 (x0, y0, x1, y1)");
          auto r = s.unchecked<2>();
          for (py::ssize_t i = 0; i < s.shape(0); ++i) {
            image_segments.push_back(ImageSegment{ImagePoint{r(i, 0), r(i, 1)}, ImagePoint{r(i, 2), r(i, 3)}});
          }
        }
        ObservationParams params;
        params.sample_spacing_px = sample_spacing_px;
        std::vector<GroundObservation> obs;
        observations_from_segments(image_segments, camera, params, obs);
        const auto n = static_cast<py::ssize_t>(obs.size());
        auto points = new_array<double>({n, 2});
        auto sigmas = new_array<double>({n});
        auto p = points.mutable_unchecked<2>();
        auto g = sigmas.mutable_unchecked<1>();
        for (py::ssize_t i = 0; i < n; ++i) {
          p(i, 0) = obs[static_cast<std::size_t>(i)].point.x;
          p(i, 1) = obs[static_cast<std::size_t>(i)].point.y;
          g(i) = obs[static_cast<std::size_t>(i)].sigma;
        }
        return py::make_tuple(points, sigmas);
      },
      py::arg("segments"), py::arg("camera"), py::kw_only(), py::arg("sample_spacing_px") = 8.0,
      "Image segments (N x 4, pixels) projected to the ground through the camera -> (points M x 2 in the robot "
      "frame, metres; sigmas M).");
  m.def(
      "visible_line_points",
      [](const std::vector<double>& pose, const std::string& field, double min_range, double max_range, double half_fov,
         double spacing, double sigma, std::uint64_t seed) {
        LineView view{min_range, max_range, half_fov, spacing, sigma};
        const auto pts = visible_line_points(field_preset(field), pose_of(pose), view, seed);
        const auto n = static_cast<py::ssize_t>(pts.size());
        auto out = new_array<double>({n, 2});
        auto a = out.mutable_unchecked<2>();
        for (py::ssize_t i = 0; i < n; ++i) {
          a(i, 0) = pts[static_cast<std::size_t>(i)].point.x;
          a(i, 1) = pts[static_cast<std::size_t>(i)].point.y;
        }
        return out;
      },
      py::arg("pose"), py::kw_only(), py::arg("field") = "msl", py::arg("min_range") = 0.3, py::arg("max_range") = 6.0,
      py::arg("half_fov") = 1.0, py::arg("spacing") = 0.1, py::arg("sigma") = 0.0, py::arg("seed") = 1,
      "Synthetic observations: the field's line points seen from pose, robot frame (N x 2, metres).");
}

}  // namespace fieldline::python
