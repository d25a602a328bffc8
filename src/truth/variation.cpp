#include "fieldline/truth/variation.hpp"

#include <cmath>
#include <stdexcept>

#include "fieldline/truth/scene.hpp"

namespace fieldline {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

const std::vector<VariationFamilyInfo>& variation_families() {
  // Defaults: a spread of venues (RoboCup MSL/SPL/humanoid halls, outdoor sun), wider than any
  // one of them. Limits: where the renderer's model stops being sensible or bounded.
  static const std::vector<VariationFamilyInfo> families = {
      {"camera",
       1.0,
       {{"height_m", 0.3, 1.2, 0.1, 3.0, "camera height above the ground"},
        {"pitch_deg", 5, 50, -10, 89, "downward pitch"},
        {"hfov_deg", 50, 120, 20, 150, "horizontal field of view (pinhole)"},
        {"roll_deg", -3, 3, -30, 30, "roll about the optical axis"}},
       "the robot's camera"},
      {"distortion",
       0.5,
       {{"k1", -0.2, 0.02, -0.5, 0.5, "radial distortion k1 (OpenCV)"},
        {"k2", 0.0, 0.03, -0.2, 0.2, "radial distortion k2 (OpenCV)"}},
       "lens distortion, halved until monotonic over the image"},
      {"line_width", 1.0, {{"width_m", 0.05, 0.12, 0.01, 0.3, "painted line width"}}, "the field's line width"},
      {"carpet",
       1.0,
       {{"red", 20, 70, 0, 255, "carpet red"},
        {"green", 90, 150, 0, 255, "carpet green"},
        {"blue", 20, 70, 0, 255, "carpet blue"},
        {"grain", 0.04, 0.3, 0, 1, "texture amplitude (relative)"},
        {"grain_per_m", 15, 60, 1, 200, "texture cells per metre"}},
       "carpet colour and texture"},
      {"stripes",
       0.7,
       {{"width_m", 0.5, 2.0, 0.1, 10, "mowing stripe width"},
        {"contrast", 0.02, 0.15, 0, 0.5, "relative brightness difference of the stripes"}},
       "mowing stripes in a uniformly drawn direction"},
      {"dim",
       0.2,
       {{"contrast", 0.25, 0.5, 0.05, 1, "scale of every pixel value"}, {"offset", 5, 20, 0, 100, "added grey level"}},
       "a dim hall: low contrast"},
      {"white_balance",
       0.4,
       {{"red_gain", 0.75, 1.25, 0.3, 3, "red channel gain"}, {"blue_gain", 0.75, 1.25, 0.3, 3, "blue channel gain"}},
       "white balance off"},
      {"vignetting", 0.4, {{"strength", 0.2, 0.6, 0, 1, "darkening at the corners"}}, "lens vignetting"},
      {"gradient",
       0.5,
       {{"strength", 0.1, 0.45, 0, 1, "brightness change across the image"}},
       "uneven lighting, a linear ramp in a uniformly drawn direction"},
      {"sun_bands",
       0.3,
       {{"gain", 1.3, 2.0, 1, 4, "brightness of the sunlit bands"},
        {"width_m", 0.3, 1.5, 0.05, 10, "band width (at most 80 % of the period)"},
        {"period_m", 1.0, 4.0, 0.2, 20, "distance between bands"},
        {"saturation", 0.3, 1.0, 0, 1, "colour kept in the bands (0: grey, 1: all)"},
        {"warmth", -0.15, 0.15, -0.5, 0.5, "red up and blue down (negative: bluish)"}},
       "sunlight through windows: bright bands on the ground, of another colour"},
      {"shadows",
       0.4,
       {{"darkness", 0.3, 0.7, 0, 0.95, "share of the light the shadow takes"},
        {"length", 0.5, 2.0, 0.05, 5, "shadow length per metre of object height"}},
       "shadows of the robots and people (needs robots or legs)"},
      {"gaussian_noise", 0.6, {{"sd", 2, 18, 0, 60, "standard deviation, grey levels"}}, "sensor noise"},
      {"salt_pepper",
       0.2,
       {{"fraction", 0.001, 0.02, 0, 0.2, "share of pixels set to black or white"}},
       "dead and hot pixels"},
      {"defocus",
       0.3,
       {{"radius_px", 0.5, 2.5, 0, 3, "blur radius (capped at the scorer's 3 px margin)"}},
       "out of focus"},
      {"motion_blur",
       0.2,
       {{"length_px", 2, 6, 0, 6, "blur length (half of it capped at the 3 px margin)"}},
       "camera motion, in a uniformly drawn direction"},
      {"jpeg", 0.4, {{"quality", 20, 80, 5, 100, "JPEG quality (IJG scale)"}}, "JPEG compression, 4:2:0"},
      {"robots",
       0.6,
       {{"count", 1, 6, 0, 12, "robots in front of the camera"},
        {"white_share", 0.2, 0.5, 0, 1, "probability that a robot is white"},
        {"distance_m", 0.8, 7, 0.3, 20, "distance from the camera"}},
       "robots of several colours (black, grey, blue, red, white)"},
      {"legs",
       0.3,
       {{"people", 1, 2, 0, 4, "people standing in view"}, {"distance_m", 0.8, 5, 0.3, 20, "distance from the camera"}},
       "legs of referees and team members"},
      {"ball", 0.5, {{"distance_m", 0.5, 5, 0.2, 20, "distance from the camera"}}, "the ball"},
      {"goal_nets",
       0.5,
       {{"spacing_m", 0.08, 0.15, 0.02, 0.5, "mesh spacing"},
        {"depth_m", 0.5, 1.0, 0.1, 3, "net depth behind the goal"}},
       "goal nets: white strings behind the goals"},
      {"worn_paint",
       0.3,
       {{"wear", 0.1, 0.4, 0, 0.9, "worn where the wear noise (0..1) exceeds 1 - wear"},
        {"patch_m", 0.2, 1.0, 0.05, 5, "size of the worn patches"}},
       "worn paint: the carpet shows through, the truth is cut there"},
  };
  return families;
}

VariationSpec VariationSpec::defaults() {
  VariationSpec spec;
  for (const VariationFamilyInfo& info : variation_families()) {
    Family family;
    family.probability = info.probability;
    for (const VariationParameterInfo& p : info.parameters) family.ranges.emplace_back(p.low, p.high);
    spec.families.push_back(family);
  }
  return spec;
}

int VariationSpec::family_index(const std::string& family) {
  const auto& families = variation_families();
  for (std::size_t i = 0; i < families.size(); ++i) {
    if (family == families[i].name) return static_cast<int>(i);
  }
  return -1;
}

int VariationSpec::parameter_index(int family, const std::string& parameter) {
  const auto& families = variation_families();
  if (family < 0 || family >= static_cast<int>(families.size())) return -1;
  const auto& parameters = families[static_cast<std::size_t>(family)].parameters;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    if (parameter == parameters[i].name) return static_cast<int>(i);
  }
  return -1;
}

void validate_variation_spec(const VariationSpec& spec) {
  const auto& families = variation_families();
  if (spec.families.size() != families.size()) throw std::invalid_argument("variation: wrong number of families");
  for (std::size_t f = 0; f < families.size(); ++f) {
    const VariationFamilyInfo& info = families[f];
    const VariationSpec::Family& family = spec.families[f];
    if (!(family.probability >= 0 && family.probability <= 1)) {
      throw std::invalid_argument(std::string(info.name) + ".probability must be in 0..1");
    }
    if (family.ranges.size() != info.parameters.size()) {
      throw std::invalid_argument(std::string(info.name) + ": wrong number of parameters");
    }
    for (std::size_t p = 0; p < info.parameters.size(); ++p) {
      const VariationParameterInfo& limit = info.parameters[p];
      const auto [low, high] = family.ranges[p];
      const std::string name = std::string(info.name) + "." + limit.name;
      if (!(low <= high)) throw std::invalid_argument(name + ": the range's low end is above its high end");
      if (!(low >= limit.min && high <= limit.max)) {
        throw std::invalid_argument(name + " (" + limit.meaning + ") must stay within " + std::to_string(limit.min) +
                                    " .. " + std::to_string(limit.max));
      }
    }
  }
}

SceneVariation draw_variation(const VariationSpec& spec, std::uint64_t seed) {
  validate_variation_spec(spec);
  SplitMix64 engine(seed ^ 0x7A41A710115EEDULL);
  SceneVariation variation;
  for (const VariationSpec::Family& family : spec.families) {
    SceneVariation::Family drawn;
    // Always drawn, applied or not, so that families stay independent of each other's settings.
    const double apply = engine.uniform();
    drawn.applied = apply < family.probability;
    for (const auto& [low, high] : family.ranges) drawn.values.push_back(engine.uniform(low, high));
    drawn.ranges = family.ranges;
    variation.families.push_back(drawn);
  }
  variation.stripe_angle = engine.uniform(0, kPi);
  variation.band_angle = engine.uniform(0, kPi);
  variation.gradient_angle = engine.uniform(0, 2 * kPi);
  variation.motion_angle = engine.uniform(0, kPi);
  variation.sun_azimuth = engine.uniform(-kPi, kPi);
  return variation;
}

bool SceneVariation::applied(const std::string& family) const {
  const int f = VariationSpec::family_index(family);
  if (f < 0 || static_cast<std::size_t>(f) >= families.size()) {
    throw std::invalid_argument("variation: unknown family '" + family + "'");
  }
  return families[static_cast<std::size_t>(f)].applied;
}

double SceneVariation::value(const std::string& family, const std::string& parameter) const {
  const int f = VariationSpec::family_index(family);
  const int p = VariationSpec::parameter_index(f, parameter);
  if (p < 0 || static_cast<std::size_t>(f) >= families.size()) {
    throw std::invalid_argument("variation: unknown parameter '" + family + "." + parameter + "'");
  }
  return families[static_cast<std::size_t>(f)].values[static_cast<std::size_t>(p)];
}

std::pair<double, double> SceneVariation::range(const std::string& family, const std::string& parameter) const {
  const int f = VariationSpec::family_index(family);
  const int p = VariationSpec::parameter_index(f, parameter);
  if (p < 0 || static_cast<std::size_t>(f) >= families.size()) {
    throw std::invalid_argument("variation: unknown parameter '" + family + "." + parameter + "'");
  }
  return families[static_cast<std::size_t>(f)].ranges[static_cast<std::size_t>(p)];
}

std::vector<std::string> SceneVariation::applied_names(const VariationSpec& spec) const {
  std::vector<std::string> names;
  const auto& info = variation_families();
  for (std::size_t f = 0; f < families.size() && f < info.size(); ++f) {
    if (families[f].applied && spec.families[f].probability < 1) names.emplace_back(info[f].name);
    if (std::string(info[f].name) == "robots" && white_robots) names.emplace_back("white_robots");
  }
  return names;
}

PinholeCamera variation_camera(const SceneVariation& variation, int width, int height) {
  const double degrees = kPi / 180;
  PinholeIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = (width / 2.0) / std::tan(variation.value("camera", "hfov_deg") * degrees / 2);
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  if (variation.applied("distortion")) {
    double k1 = variation.value("distortion", "k1"), k2 = variation.value("distortion", "k2");
    // The corner's normalised radius^2: distortion must stay monotonic (derivative of
    // r * (1 + k1 r^2 + k2 r^4) above 0.3) and invertible out to there, else it is halved.
    const double corner_x = (width / 2.0) / k.fx, corner_y = (height / 2.0) / k.fy;
    const double r2 = corner_x * corner_x + corner_y * corner_y;
    for (int halving = 0; halving < 30; ++halving) {
      const double slope = 1 + 3 * k1 * r2 + 5 * k2 * r2 * r2;
      bool ok = slope > 0.3;
      if (ok) {
        k.k1 = k1, k.k2 = k2;
        const PinholeCamera trial(k, CameraMount{});
        // The distorted corner undistorts back to itself (the renderer's rays rely on it).
        const double radial = 1 + k1 * r2 + k2 * r2 * r2;
        const auto [x, y] = trial.undistort(corner_x * radial, corner_y * radial);
        ok = std::abs(x - corner_x) < 1e-6 && std::abs(y - corner_y) < 1e-6;
      }
      if (ok) break;
      k1 /= 2, k2 /= 2;
      k.k1 = k.k2 = 0;
    }
  }
  CameraMount mount;
  mount.height = variation.value("camera", "height_m");
  mount.pitch = variation.value("camera", "pitch_deg") * degrees;
  mount.roll = variation.value("camera", "roll_deg") * degrees;
  return PinholeCamera(k, mount);
}

}  // namespace fieldline
