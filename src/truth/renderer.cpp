#include "fieldline/truth/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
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

double hit_robot(const Vec3& o, const Vec3& d, const BoxObstacle& box) {
  // Into the box's frame: translate, then rotate by -yaw.
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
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

struct ObjectHit {
  double t = kNoHit;
  Colour colour;
};

class SceneGeometry {
 public:
  explicit SceneGeometry(const Scene& scene) : scene_(scene) {
    if (scene.goals) goals_ = goal_boxes(scene.field);
  }

  ObjectHit nearest_object(const Vec3& o, const Vec3& d) const {
    ObjectHit best;
    for (const BoxObstacle& robot : scene_.robots) {
      const double t = hit_robot(o, d, robot);
      if (t < best.t) best = {t, Colour{double(robot.red), double(robot.green), double(robot.blue)}};
    }
    if (scene_.ball) {
      const double t = hit_ball(o, d, *scene_.ball);
      if (t < best.t) best = {t, Colour{225, 225, 225}};
    }
    for (const auto& box : goals_) {
      const double t = hit_box(o, d, box[0], box[1]);
      if (t < best.t) best = {t, kGoal};
    }
    return best;
  }

  bool on_carpet(const FieldPoint& g) const {
    return std::abs(g.x) <= scene_.field.carpet_half_length && std::abs(g.y) <= scene_.field.carpet_half_width;
  }

  // Painted: within half a line width of a line or an arc centre, or inside a spot.
  bool painted(const FieldPoint& g) const {
    const FieldModel& field = scene_.field;
    const double half = field.line_width / 2;
    for (const FieldLine& line : field.lines) {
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

  Colour trace(const Vec3& o, const Vec3& d) const {
    const ObjectHit object = nearest_object(o, d);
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

 private:
  const Scene& scene_;
  std::vector<std::array<Vec3, 2>> goals_;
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

}  // namespace

Image render_scene(const Scene& scene, const RenderOptions& options) {
  if (options.supersampling < 1 || options.supersampling > 4) {
    throw std::invalid_argument("render: supersampling must be in 1..4");
  }
  const PinholeCamera& camera = scene.camera;
  const int width = camera.width(), height = camera.height();
  const SceneGeometry geometry(scene);
  const Vec3 origin = camera.position_in_field(scene.pose);
  const int s = options.supersampling;
  std::vector<Colour> pixels(static_cast<std::size_t>(width) * height);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      Colour sum;
      for (int sy = 0; sy < s; ++sy) {
        for (int sx = 0; sx < s; ++sx) {
          const ImagePoint sub{u - 0.5 + (sx + 0.5) / s, v - 0.5 + (sy + 0.5) / s};
          sum = sum + geometry.trace(origin, camera.ray_direction(scene.pose, sub));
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
    if (!projection.visible || geometry.occluded(origin, p)) {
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
