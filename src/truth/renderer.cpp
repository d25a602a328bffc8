#include "fieldline/truth/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace fieldline {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNoHit = std::numeric_limits<double>::infinity();

struct Colour {
  double r = 0, g = 0, b = 0;
};
Colour operator*(Colour c, double f) { return {c.r * f, c.g * f, c.b * f}; }
Colour operator+(Colour a, Colour b) { return {a.r + b.r, a.g + b.g, a.b + b.b}; }

constexpr Colour kCarpet{38, 118, 42};
constexpr Colour kLine{236, 236, 232};
constexpr Colour kSurroundings{112, 104, 96};
constexpr Colour kGoal{242, 242, 242};

// Ray r(t) = origin + t * direction, t > 0, against an axis-aligned box [lo, hi].
double hit_box(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi) {
  double t0 = 1e-9, t1 = kNoHit;
  const double os[3] = {o.x, o.y, o.z}, ds[3] = {d.x, d.y, d.z};
  const double los[3] = {lo.x, lo.y, lo.z}, his[3] = {hi.x, hi.y, hi.z};
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(ds[axis]) < 1e-12) {
      if (os[axis] < los[axis] || os[axis] > his[axis]) return kNoHit;
      continue;
    }
    double a = (los[axis] - os[axis]) / ds[axis], b = (his[axis] - os[axis]) / ds[axis];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return kNoHit;
  }
  return t0;
}

// A robot with its yaw's cosine and sine computed once per render rather than per ray.
struct PlacedBox {
  BoxObstacle box;
  double c = 1, s = 0;
  double reach = 0;  // centre-to-corner distance on the ground
};

double hit_robot(const Vec3& o, const Vec3& d, const PlacedBox& placed) {
  const BoxObstacle& box = placed.box;
  // Into the box's frame: translate, then rotate by -yaw.
  const double c = placed.c, s = placed.s;
  const double px = o.x - box.centre.x, py = o.y - box.centre.y;
  const Vec3 local_o{c * px + s * py, -s * px + c * py, o.z};
  const Vec3 local_d{c * d.x + s * d.y, -s * d.x + c * d.y, d.z};
  return hit_box(local_o, local_d, {-box.half_length, -box.half_width, 0},
                 {box.half_length, box.half_width, box.height});
}

double hit_ball(const Vec3& o, const Vec3& d, const Ball& ball) {
  const Vec3 oc{o.x - ball.centre.x, o.y - ball.centre.y, o.z - ball.radius};
  const double b = oc.x * d.x + oc.y * d.y + oc.z * d.z;
  const double c = oc.x * oc.x + oc.y * oc.y + oc.z * oc.z - ball.radius * ball.radius;
  const double discriminant = b * b - c;  // |d| = 1
  if (discriminant < 0) return kNoHit;
  const double t = -b - std::sqrt(discriminant);
  return t > 1e-9 ? t : kNoHit;
}

// The goals' posts and crossbars as boxes.
std::vector<std::array<Vec3, 2>> goal_boxes(const FieldModel& field) {
  std::vector<std::array<Vec3, 2>> boxes;
  const double half_post = field.goal_post_diameter / 2;
  for (double side : {-1.0, 1.0}) {
    const double x = side * (field.length / 2 + field.line_width / 2 + half_post);
    for (double post : {-1.0, 1.0}) {
      const double y = post * field.goal_width / 2;
      boxes.push_back({Vec3{x - half_post, y - half_post, 0}, Vec3{x + half_post, y + half_post, field.goal_height}});
    }
    boxes.push_back({Vec3{x - half_post, -field.goal_width / 2, field.goal_height - 2 * half_post},
                     Vec3{x + half_post, field.goal_width / 2, field.goal_height}});
  }
  return boxes;
}

// Where an object can appear: a rectangle in undistorted normalised camera coordinates.
struct ViewBounds {
  double x0, x1, y0, y1;
  bool always;  // the object reaches behind the camera: no bounds
};

struct ObjectHit {
  double t = kNoHit;
  Colour colour;
};

// A randomised scene's settings, read once per render from its SceneVariation.
struct Varied {
  Colour carpet = kCarpet;
  double grain = 0.1, grain_per_m = 33;
  bool stripes = false;
  double stripe_width = 1, stripe_contrast = 0, stripe_cos = 1, stripe_sin = 0;
  bool sun_bands = false;
  double band_gain = 1, band_width = 0, band_period = 1, band_saturation = 1, band_warmth = 0;
  double band_cos = 1, band_sin = 0;
  bool shadows = false;
  double shadow_darkness = 0, shadow_length = 1;
  Vec3 to_sun{0, 0, 1};
  bool nets = false;
  double net_spacing = 0.1, net_depth = 0.7;
  bool worn = false;
  double wear = 0, wear_patch = 0.5;
};

Varied varied_settings(const SceneVariation& v) {
  Varied out;
  out.carpet = {v.value("carpet", "red"), v.value("carpet", "green"), v.value("carpet", "blue")};
  out.grain = v.value("carpet", "grain");
  out.grain_per_m = v.value("carpet", "grain_per_m");
  out.stripes = v.applied("stripes");
  out.stripe_width = v.value("stripes", "width_m");
  out.stripe_contrast = v.value("stripes", "contrast");
  out.stripe_cos = std::cos(v.stripe_angle), out.stripe_sin = std::sin(v.stripe_angle);
  out.sun_bands = v.applied("sun_bands");
  out.band_gain = v.value("sun_bands", "gain");
  out.band_period = v.value("sun_bands", "period_m");
  out.band_width = std::min(v.value("sun_bands", "width_m"), 0.8 * out.band_period);
  out.band_saturation = v.value("sun_bands", "saturation");
  out.band_warmth = v.value("sun_bands", "warmth");
  out.band_cos = std::cos(v.band_angle), out.band_sin = std::sin(v.band_angle);
  out.shadows = v.applied("shadows");
  out.shadow_darkness = v.value("shadows", "darkness");
  out.shadow_length = v.value("shadows", "length");
  // A shadow `length` times the object's height long: the sun's elevation is atan(1 / length).
  const double elevation = std::atan2(1.0, out.shadow_length);
  out.to_sun = {std::cos(v.sun_azimuth) * std::cos(elevation), std::sin(v.sun_azimuth) * std::cos(elevation),
                std::sin(elevation)};
  out.nets = v.applied("goal_nets");
  out.net_spacing = v.value("goal_nets", "spacing_m");
  out.net_depth = v.value("goal_nets", "depth_m");
  out.worn = v.applied("worn_paint");
  out.wear = v.value("worn_paint", "wear");
  out.wear_patch = v.value("worn_paint", "patch_m");
  return out;
}

// Value noise in [0, 1] fixed to the ground: a hash per cell, smoothly interpolated.
double value_noise(const FieldPoint& g, double scale, std::uint64_t seed) {
  const double x = g.x / scale, y = g.y / scale;
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double v00 = hash_unit(ix, iy, seed), v10 = hash_unit(ix + 1, iy, seed);
  const double v01 = hash_unit(ix, iy + 1, seed), v11 = hash_unit(ix + 1, iy + 1, seed);
  return (v00 * (1 - sx) + v10 * sx) * (1 - sy) + (v01 * (1 - sx) + v11 * sx) * sy;
}

// A goal net's plane: the ray meets `axis` = `at` within [lo_a, hi_a] x [lo_b, hi_b] of the
// two other axes, and only on a string (the mesh's gaps let the ray through).
struct NetPlane {
  int axis;  // 0 x, 1 y, 2 z
  double at;
  int axis_a, axis_b;
  double lo_a, hi_a, lo_b, hi_b;
};

constexpr double kNetString = 0.012;  // metres
constexpr Colour kNet{214, 214, 210};

double hit_net(const Vec3& o, const Vec3& d, const NetPlane& plane, double spacing) {
  const double os[3] = {o.x, o.y, o.z}, ds[3] = {d.x, d.y, d.z};
  if (std::abs(ds[plane.axis]) < 1e-12) return kNoHit;
  const double t = (plane.at - os[plane.axis]) / ds[plane.axis];
  if (!(t > 1e-9)) return kNoHit;
  const double a = os[plane.axis_a] + t * ds[plane.axis_a], b = os[plane.axis_b] + t * ds[plane.axis_b];
  if (a < plane.lo_a || a > plane.hi_a || b < plane.lo_b || b > plane.hi_b) return kNoHit;
  const double fa = a / spacing - std::floor(a / spacing), fb = b / spacing - std::floor(b / spacing);
  const double string = kNetString / spacing;
  return (fa < string || fb < string) ? t : kNoHit;
}

std::vector<NetPlane> net_planes(const FieldModel& field, double depth) {
  std::vector<NetPlane> planes;
  const double half_goal = field.goal_width / 2, top = field.goal_height;
  for (double side : {-1.0, 1.0}) {
    const double front = side * (field.length / 2 + field.line_width / 2 + field.goal_post_diameter);
    const double back = side * (field.length / 2 + field.line_width / 2 + depth);
    const double x0 = std::min(front, back), x1 = std::max(front, back);
    planes.push_back({0, back, 1, 2, -half_goal, half_goal, 0, top});
    planes.push_back({1, -half_goal, 0, 2, x0, x1, 0, top});
    planes.push_back({1, half_goal, 0, 2, x0, x1, 0, top});
    planes.push_back({2, top, 0, 1, x0, x1, -half_goal, half_goal});
  }
  return planes;
}

class SceneGeometry {
 public:
  explicit SceneGeometry(const Scene& scene) : scene_(scene) {
    if (scene.goals) goals_ = goal_boxes(scene.field);
    for (const BoxObstacle& robot : scene.robots) {
      robots_.push_back(
          {robot, std::cos(robot.yaw), std::sin(robot.yaw), std::hypot(robot.half_length, robot.half_width)});
    }
    // Bounding boxes that contain every point painted() can accept for a line or an arc (the
    // exact tests below decide; these only skip lines that cannot pass, so results are equal).
    const double half = scene.field.line_width / 2, slack = 2 * half + 1e-6;
    for (const FieldLine& line : scene.field.lines) {
      line_boxes_.push_back({std::min(line.start.x, line.end.x) - slack, std::min(line.start.y, line.end.y) - slack,
                             std::max(line.start.x, line.end.x) + slack, std::max(line.start.y, line.end.y) + slack});
    }
    if (scene.variation) {
      varied_ = varied_settings(*scene.variation);
      if (varied_->nets && scene.goals) nets_ = net_planes(scene.field, varied_->net_depth);
    }
    compute_view_bounds();
  }

  const std::optional<Varied>& varied() const { return varied_; }

  // The nearest object along a ray. With `view` (the ray's undistorted normalised camera
  // coordinates x, y), objects whose image bounds the ray misses are skipped: they cannot be
  // hit (the bounds contain every ray that can), so the result is the same, only faster.
  ObjectHit nearest_object(const Vec3& o, const Vec3& d, const double* view = nullptr) const {
    const auto skip = [&](const ViewBounds& b) {
      return view && !b.always && (view[0] < b.x0 || view[0] > b.x1 || view[1] < b.y0 || view[1] > b.y1);
    };
    ObjectHit best;
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      if (!robot_bounds_.empty() && skip(robot_bounds_[i])) continue;
      const PlacedBox& placed = robots_[i];
      const BoxObstacle& robot = placed.box;
      const double t = hit_robot(o, d, placed);
      if (t < best.t) best = {t, Colour{double(robot.red), double(robot.green), double(robot.blue)}};
    }
    for (std::size_t i = 0; i < nets_.size(); ++i) {
      if (!net_bounds_.empty() && skip(net_bounds_[i / 4])) continue;
      const double t = hit_net(o, d, nets_[i], varied_->net_spacing);
      if (t < best.t) best = {t, kNet};
    }
    if (scene_.ball && !(ball_bounds_ && skip(*ball_bounds_))) {
      const double t = hit_ball(o, d, *scene_.ball);
      if (t < best.t) best = {t, Colour{225, 225, 225}};
    }
    for (std::size_t i = 0; i < goals_.size(); ++i) {
      if (!goal_bounds_.empty() && skip(goal_bounds_[i])) continue;
      const auto& box = goals_[i];
      const double t = hit_box(o, d, box[0], box[1]);
      if (t < best.t) best = {t, kGoal};
    }
    return best;
  }

  // Image bounds of every object for the scene's camera and pose (see nearest_object).
  void compute_view_bounds() {
    const PinholeCamera& camera = scene_.camera;
    const Vec3 origin = camera.position_in_field(scene_.pose);
    const Matrix3 r = camera.rotation_to_field(scene_.pose);
    const auto bounds_of = [&](const std::vector<Vec3>& corners) {
      ViewBounds b{kNoHit, -kNoHit, kNoHit, -kNoHit, false};
      for (const Vec3& p : corners) {
        const Vec3 q{p.x - origin.x, p.y - origin.y, p.z - origin.z};
        // rotate_inverse: field to camera.
        const double x = r[0][0] * q.x + r[1][0] * q.y + r[2][0] * q.z;
        const double y = r[0][1] * q.x + r[1][1] * q.y + r[2][1] * q.z;
        const double z = r[0][2] * q.x + r[1][2] * q.y + r[2][2] * q.z;
        if (!(z > 1e-3)) return ViewBounds{0, 0, 0, 0, true};  // reaches behind the camera: always test
        b.x0 = std::min(b.x0, x / z), b.x1 = std::max(b.x1, x / z);
        b.y0 = std::min(b.y0, y / z), b.y1 = std::max(b.y1, y / z);
      }
      const double slack = 1e-7;  // rounding of the ray's direction, far below a pixel
      b.x0 -= slack, b.x1 += slack, b.y0 -= slack, b.y1 += slack;
      return b;
    };
    const auto box_corners = [](const Vec3& lo, const Vec3& hi) {
      std::vector<Vec3> corners;
      for (int i = 0; i < 8; ++i) {
        corners.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
      }
      return corners;
    };
    for (const PlacedBox& placed : robots_) {
      const BoxObstacle& b = placed.box;
      std::vector<Vec3> corners;
      for (int i = 0; i < 8; ++i) {
        const double lx = (i & 1) ? b.half_length : -b.half_length, ly = (i & 2) ? b.half_width : -b.half_width;
        // Slightly larger than the box, so that the bounds hold whatever the rounding.
        corners.push_back({b.centre.x + 1.001 * (placed.c * lx - placed.s * ly),
                           b.centre.y + 1.001 * (placed.s * lx + placed.c * ly), (i & 4) ? b.height * 1.001 : -1e-3});
      }
      robot_bounds_.push_back(bounds_of(corners));
    }
    if (scene_.ball) {
      const Ball& ball = *scene_.ball;
      const double r_out = ball.radius * 1.001;
      ball_bounds_ = bounds_of(box_corners({ball.centre.x - r_out, ball.centre.y - r_out, -1e-3},
                                           {ball.centre.x + r_out, ball.centre.y + r_out, 2 * r_out}));
    }
    for (const auto& box : goals_) {
      goal_bounds_.push_back(bounds_of(box_corners({box[0].x - 1e-3, box[0].y - 1e-3, box[0].z - 1e-3},
                                                   {box[1].x + 1e-3, box[1].y + 1e-3, box[1].z + 1e-3})));
    }
    for (std::size_t i = 0; i + 3 < nets_.size(); i += 4) {  // one side's four planes: back, two sides, top
      const NetPlane& back = nets_[i];
      const NetPlane& top = nets_[i + 3];
      net_bounds_.push_back(bounds_of(
          box_corners({top.lo_a - 1e-3, back.lo_a - 1e-3, -1e-3}, {top.hi_a + 1e-3, back.hi_a + 1e-3, top.at + 1e-3})));
    }
  }

  bool on_carpet(const FieldPoint& g) const {
    return std::abs(g.x) <= scene_.field.carpet_half_length && std::abs(g.y) <= scene_.field.carpet_half_width;
  }

  // Painted: within half a line width of a line or an arc centre, or inside a spot.
  bool painted(const FieldPoint& g) const {
    const FieldModel& field = scene_.field;
    const double half = field.line_width / 2;
    for (std::size_t i = 0; i < field.lines.size(); ++i) {
      const FieldLine& line = field.lines[i];
      const std::array<double, 4>& box = line_boxes_[i];
      if (g.x < box[0] || g.y < box[1] || g.x > box[2] || g.y > box[3]) continue;
      const double ex = line.end.x - line.start.x, ey = line.end.y - line.start.y;
      const double length2 = ex * ex + ey * ey;
      double t = length2 > 0 ? ((g.x - line.start.x) * ex + (g.y - line.start.y) * ey) / length2 : 0;
      // Lines end half a width beyond their centre-line ends, so corners close.
      const double overshoot = length2 > 0 ? half / std::sqrt(length2) : 0;
      t = std::clamp(t, -overshoot, 1 + overshoot);
      const double dx = g.x - (line.start.x + t * ex), dy = g.y - (line.start.y + t * ey);
      if (dx * dx + dy * dy <= half * half) return true;
    }
    for (const FieldArc& arc : field.arcs) {
      const double dx = g.x - arc.centre.x, dy = g.y - arc.centre.y;
      const double reach = arc.radius + half + 1e-6;
      if (std::abs(dx) > reach || std::abs(dy) > reach) continue;
      const double r = std::sqrt(dx * dx + dy * dy);
      if (std::abs(r - arc.radius) > half) continue;
      double angle = std::atan2(dy, dx);
      while (angle < arc.start_angle) angle += 2 * kPi;
      if (angle <= arc.end_angle) return true;
    }
    for (const FieldSpot& spot : field.spots) {
      const double dx = g.x - spot.centre.x, dy = g.y - spot.centre.y;
      if (dx * dx + dy * dy <= spot.radius * spot.radius) return true;
    }
    return false;
  }

  // Sun patches: two octaves of value noise fixed to the ground.
  bool in_sun(const FieldPoint& g) const {
    double value = 0, weight = 0, scale = 1.6, amplitude = 1;
    for (int octave = 0; octave < 2; ++octave) {
      const double x = g.x / scale, y = g.y / scale;
      const double fx = std::floor(x), fy = std::floor(y);
      const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
      const double tx = x - fx, ty = y - fy;
      const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
      const std::uint64_t seed = scene_.seed * 31 + octave;
      const double v00 = hash_unit(ix, iy, seed), v10 = hash_unit(ix + 1, iy, seed);
      const double v01 = hash_unit(ix, iy + 1, seed), v11 = hash_unit(ix + 1, iy + 1, seed);
      value += amplitude * ((v00 * (1 - sx) + v10 * sx) * (1 - sy) + (v01 * (1 - sx) + v11 * sx) * sy);
      weight += amplitude;
      scale /= 2.7;
      amplitude *= 0.5;
    }
    return value / weight > 0.6;
  }

  Colour ground_colour(const FieldPoint& g) const {
    if (varied_) return varied_ground_colour(g);
    if (!on_carpet(g)) {
      const double grain = 0.92 + 0.16 * hash_unit(std::llround(g.x * 20), std::llround(g.y * 20), scene_.seed + 7);
      return kSurroundings * grain;
    }
    // Mowing stripes 1 m wide across the length, and a fine grain fixed to the ground.
    const double stripe = (static_cast<std::int64_t>(std::floor(g.x)) & 1) ? 1.05 : 0.95;
    const double grain = 0.95 + 0.10 * hash_unit(std::llround(g.x * 33), std::llround(g.y * 33), scene_.seed + 3);
    Colour colour = painted(g) ? kLine * (0.97 + 0.03 * grain) : kCarpet * (stripe * grain);
    if (scene_.look == Look::sun && in_sun(g)) colour = colour * 1.9;
    return colour;
  }

  // Worn paint: the carpet shows where the wear noise is above 1 - wear.
  bool worn(const FieldPoint& g) const {
    return varied_ && varied_->worn && value_noise(g, varied_->wear_patch, scene_.seed * 131 + 5) > 1 - varied_->wear;
  }

  // A ground point in the shadow of a robot or a leg: the ray towards the sun hits one.
  bool in_shadow(const FieldPoint& g) const {
    const Vec3 o{g.x, g.y, 1e-6};
    for (const PlacedBox& placed : robots_) {
      const double reach = placed.reach + placed.box.height * varied_->shadow_length + 0.01;
      if (std::abs(g.x - placed.box.centre.x) > reach || std::abs(g.y - placed.box.centre.y) > reach) continue;
      if (hit_robot(o, varied_->to_sun, placed) < kNoHit) return true;
    }
    return false;
  }

  Colour varied_ground_colour(const FieldPoint& g) const {
    const Varied& v = *varied_;
    if (!on_carpet(g)) {
      const double grain = 0.92 + 0.16 * hash_unit(std::llround(g.x * 20), std::llround(g.y * 20), scene_.seed + 7);
      return kSurroundings * grain;
    }
    double stripe = 1;
    if (v.stripes) {
      const double q = (g.x * v.stripe_cos + g.y * v.stripe_sin) / v.stripe_width;
      stripe = (static_cast<std::int64_t>(std::floor(q)) & 1) ? 1 + v.stripe_contrast : 1 - v.stripe_contrast;
    }
    const double cell =
        hash_unit(std::llround(g.x * v.grain_per_m), std::llround(g.y * v.grain_per_m), scene_.seed + 3);
    const double grain = 1 - v.grain / 2 + v.grain * cell;
    const bool paint = painted(g) && !worn(g);
    Colour colour = paint ? kLine * (0.97 + 0.03 * cell) : v.carpet * (stripe * grain);
    if (v.sun_bands) {
      const double q = g.x * v.band_cos + g.y * v.band_sin;
      const double phase = q / v.band_period - std::floor(q / v.band_period);
      if (phase * v.band_period < v.band_width) {
        colour = colour * v.band_gain;
        const double grey = (colour.r + colour.g + colour.b) / 3;
        colour = Colour{grey, grey, grey} + (colour + Colour{-grey, -grey, -grey}) * v.band_saturation;
        colour.r *= 1 + v.band_warmth;
        colour.b *= 1 - v.band_warmth;
      }
    }
    if (v.shadows && in_shadow(g)) colour = colour * (1 - v.shadow_darkness);
    return colour;
  }

  // Above the horizon: a hall of walls, spectators and lights, varying with the azimuth.
  Colour background_colour(const Vec3& d) const {
    const double azimuth = std::atan2(d.y, d.x);
    const double elevation = std::asin(std::clamp(d.z, -1.0, 1.0));
    const auto column = static_cast<std::int64_t>(std::floor((azimuth + kPi) * 14));
    const auto row = static_cast<std::int64_t>(std::floor(elevation * 25));
    const double a = hash_unit(column, row, scene_.seed + 11);
    const double b = hash_unit(column, row + 1000, scene_.seed + 13);
    if (elevation > 0.35 && a > 0.85) return {250, 250, 240};  // lights
    const double base = 60 + 150 * a;
    return {base, base * (0.8 + 0.4 * b), base * (1.1 - 0.3 * b)};
  }

  // `view`: the ray's undistorted normalised camera coordinates (see nearest_object).
  Colour trace(const Vec3& o, const Vec3& d, const double* view) const {
    const ObjectHit object = nearest_object(o, d, view);
    const double t_ground = d.z < -1e-9 ? -o.z / d.z : kNoHit;
    if (object.t < t_ground) return object.colour;
    if (t_ground == kNoHit) return background_colour(d);
    return ground_colour({o.x + t_ground * d.x, o.y + t_ground * d.y});
  }

  // True if something stands between the camera at `o` and the ground point `g`.
  bool occluded(const Vec3& o, const FieldPoint& g) const {
    const Vec3 to{g.x - o.x, g.y - o.y, -o.z};
    const double distance = std::sqrt(to.x * to.x + to.y * to.y + to.z * to.z);
    const Vec3 d{to.x / distance, to.y / distance, to.z / distance};
    return nearest_object(o, d).t < distance - 1e-6;
  }

  // A truth sample is hidden when an object stands in front of it or its paint is worn away.
  bool hidden(const Vec3& o, const FieldPoint& g) const { return worn(g) || occluded(o, g); }

 private:
  const Scene& scene_;
  std::vector<std::array<Vec3, 2>> goals_;
  std::vector<PlacedBox> robots_;
  std::vector<std::array<double, 4>> line_boxes_;  // min x, min y, max x, max y
  std::optional<Varied> varied_;
  std::vector<NetPlane> nets_;
  std::vector<ViewBounds> robot_bounds_, goal_bounds_, net_bounds_;
  std::optional<ViewBounds> ball_bounds_;
};

struct LookEffects {
  double noise_sd = 0;
  bool blur = false;
  double gradient = 0;
  double contrast = 1, offset = 0;
};

LookEffects effects_of(Look look) {
  switch (look) {
    case Look::clean: return {0, false, 0, 1, 0};
    case Look::noisy: return {6, true, 0.35, 1, 0};
    case Look::hard: return {14, true, 0.45, 1, 0};
    case Look::dim: return {3, true, 0.3, 0.28, 12};
    case Look::sun: return {4, true, 0.2, 1, 0};
  }
  return {};
}

std::uint8_t to_byte(double v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

// ---- Randomised scenes: rays through a table, then lighting, blur, noise, faults. ----------

Vec3 rotate(const Matrix3& m, const Vec3& v) {
  return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
          m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

// Undistorted normalised coordinates of the sub-pixel rays. Inverting the distortion takes 20
// fixed-point iterations per ray, so with distortion it is done exactly on a grid every
// kRayGridStep sub-pixels and interpolated bilinearly in between (the distortion is smooth: the
// interpolation error is below 0.01 px for the suite's lenses); without distortion it is exact.
constexpr int kRayGridStep = 4;

class RayGrid {
 public:
  RayGrid(const PinholeCamera& camera, int s) : k_(camera.intrinsics()), s_(s) {
    distorted_ = k_.k1 != 0 || k_.k2 != 0 || k_.k3 != 0 || k_.p1 != 0 || k_.p2 != 0;
    if (!distorted_) return;
    const int columns = camera.width() * s, rows = camera.height() * s;
    columns_ = (columns - 1) / kRayGridStep + 2;
    const int grid_rows = (rows - 1) / kRayGridStep + 2;
    grid_.resize(static_cast<std::size_t>(columns_) * grid_rows);
    for (int j = 0; j < grid_rows; ++j)
      for (int i = 0; i < columns_; ++i) {
        const auto [xd, yd] = normalised(i * kRayGridStep, j * kRayGridStep);
        grid_[static_cast<std::size_t>(j) * columns_ + i] = camera.undistort(xd, yd);
      }
  }

  // The undistorted normalised coordinates of sub-pixel (column, row).
  std::array<double, 2> at(int column, int row) const {
    if (!distorted_) return normalised(column, row);
    const int i = column / kRayGridStep, j = row / kRayGridStep;
    const double tx = double(column - i * kRayGridStep) / kRayGridStep;
    const double ty = double(row - j * kRayGridStep) / kRayGridStep;
    const auto& a = grid_[static_cast<std::size_t>(j) * columns_ + i];
    const auto& b = grid_[static_cast<std::size_t>(j) * columns_ + i + 1];
    const auto& c = grid_[static_cast<std::size_t>(j + 1) * columns_ + i];
    const auto& d = grid_[static_cast<std::size_t>(j + 1) * columns_ + i + 1];
    return {(a[0] * (1 - tx) + b[0] * tx) * (1 - ty) + (c[0] * (1 - tx) + d[0] * tx) * ty,
            (a[1] * (1 - tx) + b[1] * tx) * (1 - ty) + (c[1] * (1 - tx) + d[1] * tx) * ty};
  }

 private:
  std::array<double, 2> normalised(int column, int row) const {
    return {((column + 0.5) / s_ - 0.5 - k_.cx) / k_.fx, ((row + 0.5) / s_ - 0.5 - k_.cy) / k_.fy};
  }
  PinholeIntrinsics k_;
  int s_;
  bool distorted_ = false;
  int columns_ = 0;
  std::vector<std::array<double, 2>> grid_;
};

// One-dimensional weights of a defocus of radius r (a box with soft ends), at most 7 taps.
std::vector<double> defocus_weights(double radius) {
  const int reach = std::min(3, static_cast<int>(std::ceil(radius)));
  std::vector<double> w(static_cast<std::size_t>(2 * reach + 1));
  double sum = 0;
  for (int k = -reach; k <= reach; ++k) {
    w[static_cast<std::size_t>(k + reach)] = std::clamp(radius + 0.5 - std::abs(k), 0.0, 1.0);
    sum += w[static_cast<std::size_t>(k + reach)];
  }
  for (double& v : w) v /= sum;
  return w;
}

void defocus(std::vector<Colour>& pixels, int width, int height, double radius) {
  const std::vector<double> w = defocus_weights(radius);
  const int reach = static_cast<int>(w.size() / 2);
  std::vector<Colour> tmp(pixels.size());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      Colour sum;
      for (int k = -reach; k <= reach; ++k) {
        sum = sum + pixels[static_cast<std::size_t>(y) * width + std::clamp(x + k, 0, width - 1)] *
                        w[static_cast<std::size_t>(k + reach)];
      }
      tmp[static_cast<std::size_t>(y) * width + x] = sum;
    }
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      Colour sum;
      for (int k = -reach; k <= reach; ++k) {
        sum = sum + tmp[static_cast<std::size_t>(std::clamp(y + k, 0, height - 1)) * width + x] *
                        w[static_cast<std::size_t>(k + reach)];
      }
      pixels[static_cast<std::size_t>(y) * width + x] = sum;
    }
}

// A straight motion of `length` px at `angle`: the mean of length + 1 bilinear samples
// centred on the pixel (at most 7), so the blur is symmetric and lines do not move.
void motion_blur(std::vector<Colour>& pixels, int width, int height, double length, double angle) {
  const int taps = std::clamp(static_cast<int>(std::ceil(length)) + 1, 2, 7);
  const double dx = std::cos(angle), dy = std::sin(angle);
  const std::vector<Colour> source = pixels;
  const auto at = [&](int x, int y) -> const Colour& {
    return source[static_cast<std::size_t>(std::clamp(y, 0, height - 1)) * width + std::clamp(x, 0, width - 1)];
  };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      Colour sum;
      for (int k = 0; k < taps; ++k) {
        const double offset = length * (double(k) / (taps - 1) - 0.5);
        const double u = x + offset * dx, v = y + offset * dy;
        const double fu = std::floor(u), fv = std::floor(v);
        const int iu = static_cast<int>(fu), iv = static_cast<int>(fv);
        const double tu = u - fu, tv = v - fv;
        sum = sum + (at(iu, iv) * (1 - tu) + at(iu + 1, iv) * tu) * (1 - tv) +
              (at(iu, iv + 1) * (1 - tu) + at(iu + 1, iv + 1) * tu) * tv;
      }
      pixels[static_cast<std::size_t>(y) * width + x] = sum * (1.0 / taps);
    }
}

// A JPEG round trip (baseline, JFIF colour conversion, 4:2:0 chroma, the standard's Annex K
// tables scaled by quality as libjpeg does): the 8x8 block artefacts and the chroma smear of a
// compressed camera stream, without a file.
constexpr int kLumaTable[64] = {16, 11, 10, 16, 24,  40,  51,  61,  12, 12, 14, 19, 26,  58,  60,  55,
                                14, 13, 16, 24, 40,  57,  69,  56,  14, 17, 22, 29, 51,  87,  80,  62,
                                18, 22, 37, 56, 68,  109, 103, 77,  24, 35, 55, 64, 81,  104, 113, 92,
                                49, 64, 78, 87, 103, 121, 120, 101, 72, 92, 95, 98, 112, 100, 103, 99};
constexpr int kChromaTable[64] = {17, 18, 24, 47, 99, 99, 99, 99, 18, 21, 26, 66, 99, 99, 99, 99,
                                  24, 26, 56, 99, 99, 99, 99, 99, 47, 66, 99, 99, 99, 99, 99, 99,
                                  99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99,
                                  99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99};

// Quantises a plane (w x h, values 0..255) in 8x8 blocks, edges replicated, in place.
void jpeg_plane(std::vector<double>& plane, int w, int h, const int (&base)[64], double quality) {
  const double q = std::clamp(quality, 1.0, 100.0);
  const double scale = q < 50 ? 5000 / q : 200 - 2 * q;
  double table[64];
  for (int i = 0; i < 64; ++i) table[i] = std::clamp(std::floor((base[i] * scale + 50) / 100), 1.0, 255.0);
  double cosines[8][8];
  for (int u = 0; u < 8; ++u)
    for (int x = 0; x < 8; ++x)
      cosines[u][x] = (u == 0 ? std::sqrt(0.125) : 0.5) * std::cos((2 * x + 1) * u * kPi / 16);
  double block[8][8], tmp[8][8];
  for (int by = 0; by < h; by += 8)
    for (int bx = 0; bx < w; bx += 8) {
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
          block[y][x] = plane[static_cast<std::size_t>(std::min(by + y, h - 1)) * w + std::min(bx + x, w - 1)] - 128;
      for (int y = 0; y < 8; ++y)  // rows
        for (int u = 0; u < 8; ++u) {
          double sum = 0;
          for (int x = 0; x < 8; ++x) sum += cosines[u][x] * block[y][x];
          tmp[y][u] = sum;
        }
      for (int v = 0; v < 8; ++v)  // columns, then quantise
        for (int u = 0; u < 8; ++u) {
          double sum = 0;
          for (int y = 0; y < 8; ++y) sum += cosines[v][y] * tmp[y][u];
          const double step = table[v * 8 + u];
          block[v][u] = std::round(sum / step) * step;
        }
      for (int v = 0; v < 8; ++v)  // inverse: columns
        for (int y = 0; y < 8; ++y) {
          double sum = 0;
          for (int vv = 0; vv < 8; ++vv) sum += cosines[vv][y] * block[vv][v];
          tmp[y][v] = sum;
        }
      for (int y = 0; y < 8 && by + y < h; ++y)  // rows
        for (int x = 0; x < 8 && bx + x < w; ++x) {
          double sum = 0;
          for (int u = 0; u < 8; ++u) sum += cosines[u][x] * tmp[y][u];
          plane[static_cast<std::size_t>(by + y) * w + bx + x] = std::clamp(sum + 128, 0.0, 255.0);
        }
    }
}

void jpeg_round_trip(std::vector<std::uint8_t>& rgb, int width, int height, double quality) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  const int cw = (width + 1) / 2, ch = (height + 1) / 2;
  std::vector<double> luma_plane(n), cb(static_cast<std::size_t>(cw) * ch, 0), cr(cb.size(), 0);
  std::vector<int> count(cb.size(), 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* p = &rgb[3 * (static_cast<std::size_t>(y) * width + x)];
      const double r = p[0], g = p[1], b = p[2];
      luma_plane[static_cast<std::size_t>(y) * width + x] = 0.299 * r + 0.587 * g + 0.114 * b;
      const std::size_t c = static_cast<std::size_t>(y / 2) * cw + x / 2;
      cb[c] += -0.168736 * r - 0.331264 * g + 0.5 * b + 128;
      cr[c] += 0.5 * r - 0.418688 * g - 0.081312 * b + 128;
      ++count[c];
    }
  for (std::size_t c = 0; c < cb.size(); ++c) cb[c] /= count[c], cr[c] /= count[c];
  jpeg_plane(luma_plane, width, height, kLumaTable, quality);
  jpeg_plane(cb, cw, ch, kChromaTable, quality);
  jpeg_plane(cr, cw, ch, kChromaTable, quality);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double yy = luma_plane[static_cast<std::size_t>(y) * width + x];
      const std::size_t c = static_cast<std::size_t>(y / 2) * cw + x / 2;
      const double b = cb[c] - 128, r = cr[c] - 128;
      std::uint8_t* p = &rgb[3 * (static_cast<std::size_t>(y) * width + x)];
      p[0] = to_byte(yy + 1.402 * r);
      p[1] = to_byte(yy - 0.344136 * b - 0.714136 * r);
      p[2] = to_byte(yy + 1.772 * b);
    }
}

Image render_varied(const Scene& scene, const RenderOptions& options, const SceneGeometry& geometry) {
  const SceneVariation& variation = *scene.variation;
  const PinholeCamera& camera = scene.camera;
  const int width = camera.width(), height = camera.height();
  const int s = options.supersampling;
  const Vec3 origin = camera.position_in_field(scene.pose);
  const Matrix3 rotation = camera.rotation_to_field(scene.pose);
  const RayGrid rays(camera, s);
  const auto trace_sub = [&](int column, int row) {
    const std::array<double, 2> view = rays.at(column, row);
    const double x = view[0], y = view[1];
    const double norm = std::sqrt(x * x + y * y + 1);
    return geometry.trace(origin, rotate(rotation, Vec3{x / norm, y / norm, 1 / norm}), view.data());
  };
  // Adaptive anti-aliasing: one ray per pixel (its first sub-pixel), then all s x s where the
  // pixel differs from a neighbour by more than kEdgeLevels (an edge of a line, an object or a
  // band); flat carpet keeps its one ray. About a fifth of the rays of full supersampling.
  constexpr double kEdgeLevels = 24;
  std::vector<Colour> pixels(static_cast<std::size_t>(width) * height);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) pixels[static_cast<std::size_t>(v) * width + u] = trace_sub(u * s, v * s);
  if (s > 1) {
    std::vector<std::uint8_t> edge(pixels.size(), 0);
    const auto differs = [](const Colour& a, const Colour& b) {
      return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b) > kEdgeLevels;
    };
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * width + u;
        if (u + 1 < width && differs(pixels[i], pixels[i + 1])) edge[i] = edge[i + 1] = 1;
        if (v + 1 < height && differs(pixels[i], pixels[i + width])) edge[i] = edge[i + width] = 1;
      }
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * width + u;
        if (!edge[i]) continue;
        Colour sum = pixels[i];  // sub-pixel (0, 0), traced above
        for (int sy = 0; sy < s; ++sy)
          for (int sx = 0; sx < s; ++sx) {
            if (sx != 0 || sy != 0) sum = sum + trace_sub(u * s + sx, v * s + sy);
          }
        pixels[i] = sum * (1.0 / (s * s));
      }
  }

  // Light and lens, before the sensor: white balance, vignetting, a gradient, a dim hall.
  const bool balance = variation.applied("white_balance");
  const double red_gain = balance ? variation.value("white_balance", "red_gain") : 1;
  const double blue_gain = balance ? variation.value("white_balance", "blue_gain") : 1;
  const double vignetting = variation.applied("vignetting") ? variation.value("vignetting", "strength") : 0;
  const double gradient = variation.applied("gradient") ? variation.value("gradient", "strength") : 0;
  const double gx = std::cos(variation.gradient_angle), gy = std::sin(variation.gradient_angle);
  const bool dim = variation.applied("dim");
  const double contrast = dim ? variation.value("dim", "contrast") : 1,
               offset = dim ? variation.value("dim", "offset") : 0;
  const double corner2 = 0.25 * (double(width) * width + double(height) * height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      Colour& c = pixels[static_cast<std::size_t>(y) * width + x];
      const double dx = x - (width - 1) / 2.0, dy = y - (height - 1) / 2.0;
      const double light = (1 + gradient * ((x / double(width) - 0.5) * gx + (y / double(height) - 0.5) * gy)) *
                           (1 - vignetting * (dx * dx + dy * dy) / corner2);
      c = Colour{c.r * red_gain, c.g, c.b * blue_gain} * (light * contrast) + Colour{offset, offset, offset};
    }
  if (variation.applied("defocus")) defocus(pixels, width, height, variation.value("defocus", "radius_px"));
  if (variation.applied("motion_blur")) {
    motion_blur(pixels, width, height, variation.value("motion_blur", "length_px"), variation.motion_angle);
  }

  // The sensor: Gaussian noise (the sum of four uniforms, scaled to sd 1: cheap and close to
  // normal), then dead and hot pixels, then the camera's JPEG stream.
  SplitMix64 engine(scene.seed ^ 0xC0FFEE5EED5ULL);
  const double noise_sd = variation.applied("gaussian_noise") ? variation.value("gaussian_noise", "sd") : 0;
  const double salt_pepper = variation.applied("salt_pepper") ? variation.value("salt_pepper", "fraction") : 0;
  const auto normal = [&engine] {
    return (engine.uniform() + engine.uniform() + engine.uniform() + engine.uniform() - 2) * 1.7320508075688772;
  };
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(width) * height * 3);
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    Colour c = pixels[i];
    if (noise_sd > 0) c = c + Colour{noise_sd * normal(), noise_sd * normal(), noise_sd * normal()};
    rgb[3 * i] = to_byte(c.r), rgb[3 * i + 1] = to_byte(c.g), rgb[3 * i + 2] = to_byte(c.b);
    if (salt_pepper > 0 && engine.uniform() < salt_pepper) {
      const std::uint8_t level = engine.uniform() < 0.5 ? 0 : 255;
      rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = level;
    }
  }
  if (variation.applied("jpeg")) jpeg_round_trip(rgb, width, height, variation.value("jpeg", "quality"));

  Image image(width, height, options.colour ? PixelFormat::rgb8 : PixelFormat::grey8);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* p = &rgb[3 * (static_cast<std::size_t>(y) * width + x)];
      if (options.colour) {
        std::uint8_t* q = image.row(y) + 3 * x;
        q[0] = p[0], q[1] = p[1], q[2] = p[2];
      } else {
        image.row(y)[x] = luma(p[0], p[1], p[2]);
      }
    }
  }
  return image;
}

}  // namespace

Image render_scene(const Scene& scene, const RenderOptions& options) {
  if (options.supersampling < 1 || options.supersampling > 4) {
    throw std::invalid_argument("render: supersampling must be in 1..4");
  }
  const PinholeCamera& camera = scene.camera;
  const int width = camera.width(), height = camera.height();
  const SceneGeometry geometry(scene);
  if (scene.variation) return render_varied(scene, options, geometry);
  const Vec3 origin = camera.position_in_field(scene.pose);
  const Matrix3 rotation = camera.rotation_to_field(scene.pose);
  const PinholeIntrinsics& k = camera.intrinsics();
  const int s = options.supersampling;
  std::vector<Colour> pixels(static_cast<std::size_t>(width) * height);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      Colour sum;
      for (int sy = 0; sy < s; ++sy) {
        for (int sx = 0; sx < s; ++sx) {
          const ImagePoint sub{u - 0.5 + (sx + 0.5) / s, v - 0.5 + (sy + 0.5) / s};
          // camera.ray_direction(scene.pose, sub) step by step (the same operations, so the same
          // bits), keeping the undistorted coordinates for the objects' image bounds.
          const auto [x, y] = camera.undistort((sub.u - k.cx) / k.fx, (sub.v - k.cy) / k.fy);
          const double norm = std::sqrt(x * x + y * y + 1);
          const double view[2] = {x, y};
          sum = sum + geometry.trace(origin, rotate(rotation, Vec3{x / norm, y / norm, 1 / norm}), view);
        }
      }
      pixels[static_cast<std::size_t>(v) * width + u] = sum * (1.0 / (s * s));
    }
  }

  const LookEffects fx = effects_of(scene.look);
  if (fx.blur) {  // separable 1-2-1 kernel, borders replicated
    std::vector<Colour> tmp(pixels.size());
    const auto at = [&](const std::vector<Colour>& img, int x, int y) -> const Colour& {
      return img[static_cast<std::size_t>(std::clamp(y, 0, height - 1)) * width + std::clamp(x, 0, width - 1)];
    };
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        tmp[static_cast<std::size_t>(y) * width + x] =
            (at(pixels, x - 1, y) + at(pixels, x, y) * 2 + at(pixels, x + 1, y)) * 0.25;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        pixels[static_cast<std::size_t>(y) * width + x] =
            (at(tmp, x, y - 1) + at(tmp, x, y) * 2 + at(tmp, x, y + 1)) * 0.25;
  }

  SplitMix64 engine(scene.seed ^ 0xA5A5A5A5DEADBEEFULL);
  const double gradient_angle = engine.uniform(0, 2 * kPi);
  const double gx = std::cos(gradient_angle), gy = std::sin(gradient_angle);
  Image image(width, height, options.colour ? PixelFormat::rgb8 : PixelFormat::grey8);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      Colour c = pixels[static_cast<std::size_t>(y) * width + x];
      const double light = 1 + fx.gradient * ((x / double(width) - 0.5) * gx + (y / double(height) - 0.5) * gy);
      c = c * (light * fx.contrast) + Colour{fx.offset, fx.offset, fx.offset};
      if (fx.noise_sd > 0) {
        c = c + Colour{fx.noise_sd * engine.normal(), fx.noise_sd * engine.normal(), fx.noise_sd * engine.normal()};
      }
      const std::uint8_t r = to_byte(c.r), g = to_byte(c.g), b = to_byte(c.b);
      if (options.colour) {
        std::uint8_t* p = image.row(y) + 3 * x;
        p[0] = r, p[1] = g, p[2] = b;
      } else {
        image.row(y)[x] = luma(r, g, b);
      }
    }
  }
  return image;
}

double GroundTruth::visible_line_length(double min_width_px) const {
  double total = 0;
  for (const TruthPiece& piece : lines) {
    for (std::size_t i = 1; i < piece.samples.size(); ++i) {
      const TruthSample& a = piece.samples[i - 1];
      const TruthSample& b = piece.samples[i];
      if (a.half_width + b.half_width >= min_width_px) total += std::hypot(b.u - a.u, b.v - a.v);
    }
  }
  return total;
}

namespace {

// Walks a curve given as point(s) for s in [0, length], and appends its visible runs.
template <typename PointAt, typename TangentAt>
void trace_curve(const Scene& scene, const SceneGeometry& geometry, const Vec3& origin, const std::string& name,
                 double length, double half_width_m, PointAt point_at, TangentAt tangent_at, double ground_step,
                 double image_step, std::vector<TruthPiece>& out) {
  const PinholeCamera& camera = scene.camera;
  const int n = std::max(1, static_cast<int>(std::ceil(length / ground_step)));
  TruthPiece piece{name, {}};
  TruthSample last_candidate{};
  bool have_candidate = false;
  const auto close_piece = [&]() {
    if (have_candidate && (piece.samples.empty() || piece.samples.back().u != last_candidate.u ||
                           piece.samples.back().v != last_candidate.v)) {
      piece.samples.push_back(last_candidate);
    }
    if (piece.samples.size() >= 2) out.push_back(piece);
    piece.samples.clear();
    have_candidate = false;
  };
  for (int i = 0; i <= n; ++i) {
    const double s = length * i / n;
    const FieldPoint p = point_at(s);
    const Projection projection = camera.project(scene.pose, p);
    if (!projection.visible || geometry.hidden(origin, p)) {
      close_piece();
      continue;
    }
    TruthSample sample{projection.pixel.u, projection.pixel.v, 0};
    if (half_width_m > 0) {
      // Half-width measured perpendicular to the projected line: project a point half a line width
      // to the side, and take its distance from the projected centre line's local tangent.
      const FieldPoint t = tangent_at(s);
      const FieldPoint side{p.x - t.y * half_width_m, p.y + t.x * half_width_m};
      const Projection along = camera.project(scene.pose, FieldPoint{p.x + t.x * 0.01, p.y + t.y * 0.01});
      const Projection across = camera.project(scene.pose, side);
      double tu = along.pixel.u - sample.u, tv = along.pixel.v - sample.v;
      const double norm = std::hypot(tu, tv);
      if (norm > 1e-12) {
        tu /= norm, tv /= norm;
        sample.half_width = std::abs(tu * (across.pixel.v - sample.v) - tv * (across.pixel.u - sample.u));
      }
    }
    if (piece.samples.empty() ||
        std::hypot(sample.u - piece.samples.back().u, sample.v - piece.samples.back().v) >= image_step) {
      piece.samples.push_back(sample);
      have_candidate = false;
    } else {
      last_candidate = sample;
      have_candidate = true;
    }
  }
  close_piece();
}

}  // namespace

GroundTruth ground_truth(const Scene& scene, double ground_step, double image_step) {
  GroundTruth truth;
  truth.width = scene.camera.width();
  truth.height = scene.camera.height();
  truth.pose = scene.pose;
  const SceneGeometry geometry(scene);
  const Vec3 origin = scene.camera.position_in_field(scene.pose);
  const FieldModel& field = scene.field;
  const auto add_line = [&](const std::string& name, FieldPoint a, FieldPoint b, double half_width,
                            std::vector<TruthPiece>& out) {
    const double length = std::hypot(b.x - a.x, b.y - a.y);
    if (length <= 0) return;
    const FieldPoint t{(b.x - a.x) / length, (b.y - a.y) / length};
    trace_curve(
        scene, geometry, origin, name, length, half_width,
        [&](double s) {
          return FieldPoint{a.x + t.x * s, a.y + t.y * s};
        },
        [&](double) { return t; }, ground_step, image_step, out);
  };
  for (const FieldLine& line : field.lines)
    add_line(line.name, line.start, line.end, field.line_width / 2, truth.lines);
  for (const FieldArc& arc : field.arcs) {
    const double length = arc.radius * (arc.end_angle - arc.start_angle);
    trace_curve(
        scene, geometry, origin, arc.name, length, field.line_width / 2,
        [&](double s) {
          const double a = arc.start_angle + s / arc.radius;
          return FieldPoint{arc.centre.x + arc.radius * std::cos(a), arc.centre.y + arc.radius * std::sin(a)};
        },
        [&](double s) {
          const double a = arc.start_angle + s / arc.radius;
          return FieldPoint{-std::sin(a), std::cos(a)};
        },
        ground_step, image_step, truth.lines);
  }
  const double hx = field.carpet_half_length, hy = field.carpet_half_width;
  add_line("carpet edge right", {-hx, -hy}, {hx, -hy}, 0, truth.limits);
  add_line("carpet edge opponent", {hx, -hy}, {hx, hy}, 0, truth.limits);
  add_line("carpet edge left", {hx, hy}, {-hx, hy}, 0, truth.limits);
  add_line("carpet edge own", {-hx, hy}, {-hx, -hy}, 0, truth.limits);
  truth.features = feature_truth(scene, [&](const FieldPoint& p) { return geometry.occluded(origin, p); });
  return truth;
}

}  // namespace fieldline
