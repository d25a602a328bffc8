// Randomised scenes (variation.hpp): the five looks render as before, randomised scenes are
// deterministic, every family is applied as drawn and moves the truth only where it must, and
// the suite file's ranges are the ones drawn from.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "fieldline/config/scene_files.hpp"
#include "fieldline/truth/renderer.hpp"
#include "fieldline/truth/suite.hpp"
#include "fieldline/truth/variation.hpp"

namespace fieldline {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::uint64_t image_hash(const Image& image) {  // FNV-1a over the pixel bytes
  std::uint64_t h = 1469598103934665603ULL;
  const int row_bytes = image.width() * (image.format() == PixelFormat::rgb8 ? 3 : 1);
  for (int y = 0; y < image.height(); ++y) {
    const std::uint8_t* row = image.row(y);
    for (int x = 0; x < row_bytes; ++x) h = (h ^ row[x]) * 1099511628211ULL;
  }
  return h;
}

bool same(const Image& a, const Image& b) { return image_hash(a) == image_hash(b) && a.width() == b.width(); }

// data/cameras/msl_front.yaml, the standard suite's camera.
PinholeCamera msl_front() {
  PinholeIntrinsics k;
  k.fx = k.fy = 320;
  k.k1 = -0.05;
  k.k2 = 0.01;
  CameraMount mount;
  mount.height = 0.75;
  mount.pitch = 0.349;
  return PinholeCamera(k, mount);
}

// Hashes of render_scene's output for the standard suite's camera and random_scene, computed
// with the renderer as it was before randomised scenes were added (main at f46d73a).
TEST(Variation, TheFiveLooksRenderExactlyAsBefore) {
  struct Case {
    Look look;
    std::uint64_t seed;
    int width, height;
    std::uint64_t hash;
  };
  const Case cases[] = {
      {Look::clean, 1, 320, 200, 0x8aba4a8c8ced878aULL}, {Look::clean, 2026, 320, 200, 0x07848d1ec765efe8ULL},
      {Look::noisy, 1, 320, 200, 0x693239202dc1354bULL}, {Look::noisy, 2026, 320, 200, 0xce7237e31e28854dULL},
      {Look::hard, 1, 320, 200, 0x9578dd70181f093cULL},  {Look::hard, 2026, 320, 200, 0x2d56616997546f70ULL},
      {Look::dim, 1, 320, 200, 0x5b015f41ca399e90ULL},   {Look::dim, 2026, 320, 200, 0xadce76742f627d5eULL},
      {Look::sun, 1, 320, 200, 0x5733b26e882bd8ccULL},   {Look::sun, 2026, 320, 200, 0x52e7974dc184fb99ULL},
      {Look::hard, 1, 640, 480, 0x2961f0d70a950b26ULL},
  };
  const FieldModel field = field_preset("msl");
  for (const Case& c : cases) {
    const SuiteScene s = random_scene(field, msl_front().resized(c.width, c.height), c.look, c.seed, 100);
    EXPECT_EQ(image_hash(render_scene(s.scene)), c.hash) << look_name(c.look) << " seed " << c.seed;
  }
}

// A spec with every family off except those named, each with its full default range.
VariationSpec only(std::initializer_list<const char*> families) {
  VariationSpec spec = VariationSpec::defaults();
  for (std::size_t f = 0; f < spec.families.size(); ++f) {
    const std::string name = variation_families()[f].name;
    bool on = name == "camera" || name == "line_width" || name == "carpet";
    for (const char* wanted : families) on = on || name == wanted;
    spec.families[f].probability = on ? 1 : 0;
  }
  return spec;
}

void set_range(VariationSpec& spec, const char* family, const char* parameter, double low, double high) {
  const int f = VariationSpec::family_index(family);
  const int p = VariationSpec::parameter_index(f, parameter);
  ASSERT_GE(p, 0) << family << "." << parameter;
  spec.families[static_cast<std::size_t>(f)].ranges[static_cast<std::size_t>(p)] = {low, high};
}

// A fixed camera (1 m up, 30 degrees down, 90 degrees wide, no distortion) looking along +x
// from (-3, 0) at the halfway line.
VariationSpec fixed_camera(VariationSpec spec, double height = 1.0, double pitch_deg = 30, double hfov_deg = 90) {
  set_range(spec, "camera", "height_m", height, height);
  set_range(spec, "camera", "pitch_deg", pitch_deg, pitch_deg);
  set_range(spec, "camera", "hfov_deg", hfov_deg, hfov_deg);
  set_range(spec, "camera", "roll_deg", 0, 0);
  return spec;
}

Scene varied(const VariationSpec& spec, std::uint64_t seed, int width = 320, int height = 200,
             RobotPose pose = {-3, 0, 0}) {
  const SceneVariation v = draw_variation(spec, seed);
  return make_varied_scene(field_preset("msl"), v, variation_camera(v, width, height), pose, seed);
}

TEST(Variation, SameSeedSameImageOtherSeedOtherImage) {
  const VariationSpec spec = VariationSpec::defaults();
  const FieldModel field = field_preset("msl");
  for (std::uint64_t seed : {1000u, 1003u, 5000u}) {
    const SuiteScene a = random_varied_scene(field, draw_variation(spec, seed), 320, 200, seed, 100);
    const SuiteScene b = random_varied_scene(field, draw_variation(spec, seed), 320, 200, seed, 100);
    EXPECT_TRUE(same(render_scene(a.scene), render_scene(b.scene))) << seed;
    EXPECT_EQ(a.truth.visible_line_length(), b.truth.visible_line_length());
  }
  const SuiteScene a = random_varied_scene(field, draw_variation(spec, 1000), 320, 200, 1000, 100);
  const SuiteScene c = random_varied_scene(field, draw_variation(spec, 1001), 320, 200, 1001, 100);
  EXPECT_FALSE(same(render_scene(a.scene), render_scene(c.scene)));
}

TEST(Variation, DrawsStayInTheirRangesAndFamiliesAreIndependent) {
  const VariationSpec spec = VariationSpec::defaults();
  int applied_jpeg = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const SceneVariation v = draw_variation(spec, seed);
    for (std::size_t f = 0; f < spec.families.size(); ++f) {
      for (std::size_t p = 0; p < spec.families[f].ranges.size(); ++p) {
        EXPECT_GE(v.families[f].values[p], spec.families[f].ranges[p].first);
        EXPECT_LE(v.families[f].values[p], spec.families[f].ranges[p].second);
      }
    }
    applied_jpeg += v.applied("jpeg");
  }
  // jpeg's probability is 0.4: 200 scenes give 80 +- 3 sd (about 21).
  EXPECT_GT(applied_jpeg, 59);
  EXPECT_LT(applied_jpeg, 101);
  // Switching one family off changes nothing else that is drawn.
  VariationSpec without_sun = spec;
  without_sun.families[static_cast<std::size_t>(VariationSpec::family_index("sun_bands"))].probability = 0;
  const SceneVariation a = draw_variation(spec, 7), b = draw_variation(without_sun, 7);
  for (std::size_t f = 0; f < a.families.size(); ++f) {
    EXPECT_EQ(a.families[f].values, b.families[f].values);
    if (std::string(variation_families()[f].name) != "sun_bands") {
      EXPECT_EQ(a.families[f].applied, b.families[f].applied);
    }
  }
  EXPECT_FALSE(b.applied("sun_bands"));
}

// The halfway line seen straight ahead at distance d from a camera h up, pitched p down: its
// image row at the centre column is cy + f tan(atan(h / d) - p), f = (w / 2) / tan(hfov / 2).
double expected_row(double h, double pitch_deg, double hfov_deg, double d, int width, int height) {
  const double f = (width / 2.0) / std::tan(hfov_deg * kPi / 360);
  return (height - 1) / 2.0 + f * std::tan(std::atan(h / d) - pitch_deg * kPi / 180);
}

double truth_row_at_centre(const GroundTruth& truth, const std::string& line, double cu) {
  double best = 1e9, row = -1;
  for (const TruthPiece& piece : truth.lines) {
    if (piece.line != line) continue;
    for (const TruthSample& s : piece.samples) {
      if (std::abs(s.u - cu) < best) best = std::abs(s.u - cu), row = s.v;
    }
  }
  return best < 2 ? row : -1;
}

TEST(Variation, TheDrawnCameraMovesTheTruth) {
  const struct { double height, pitch, hfov; } cameras[] = {{1.0, 30, 90}, {0.4, 10, 60}, {1.2, 45, 110}};
  const FieldModel field = field_preset("msl");
  std::string halfway;
  for (const FieldLine& line : field.lines) {
    if (line.start.x == 0 && line.end.x == 0) halfway = line.name;
  }
  ASSERT_FALSE(halfway.empty());
  for (const auto& c : cameras) {
    const Scene scene = varied(fixed_camera(only({}), c.height, c.pitch, c.hfov), 11, 320, 240);
    EXPECT_NEAR(scene.camera.intrinsics().fx, 160 / std::tan(c.hfov * kPi / 360), 1e-9);
    EXPECT_NEAR(scene.camera.mount().height, c.height, 1e-12);
    const GroundTruth truth = ground_truth(scene);
    // The truth is the line's centre, projected through the drawn camera.
    EXPECT_NEAR(truth_row_at_centre(truth, halfway, 159.5), expected_row(c.height, c.pitch, c.hfov, 3, 320, 240), 0.05)
        << c.height << " " << c.pitch << " " << c.hfov;
  }
  // The drawn line width is the truth's: the projected half-width scales with it.
  VariationSpec thin = fixed_camera(only({})), wide = fixed_camera(only({}));
  set_range(thin, "line_width", "width_m", 0.05, 0.05);
  set_range(wide, "line_width", "width_m", 0.10, 0.10);
  const GroundTruth a = ground_truth(varied(thin, 11)), b = ground_truth(varied(wide, 11));
  ASSERT_FALSE(a.lines.empty());
  const double ratio = b.lines.front().samples.front().half_width / a.lines.front().samples.front().half_width;
  EXPECT_NEAR(ratio, 2.0, 0.05);
}

std::size_t sample_count(const GroundTruth& truth) {
  std::size_t n = 0;
  for (const TruthPiece& piece : truth.lines) n += piece.samples.size();
  return n;
}

TEST(Variation, AWhiteRobotHidesTheTruthWhereItStands) {
  VariationSpec spec = fixed_camera(only({"robots"}));
  set_range(spec, "robots", "count", 1, 1);
  set_range(spec, "robots", "white_share", 1, 1);
  set_range(spec, "robots", "distance_m", 3, 3);  // on the halfway line, 3 m ahead
  Scene with = varied(spec, 21);
  ASSERT_EQ(with.robots.size(), 1u);
  EXPECT_TRUE(with.variation->white_robots);
  EXPECT_GE(with.robots[0].red, 225);
  EXPECT_GE(with.robots[0].blue, 225);
  Scene without = with;
  without.robots.clear();
  const GroundTruth hidden = ground_truth(with), open = ground_truth(without);
  EXPECT_LT(sample_count(hidden), sample_count(open) - 5);
  // Every truth sample the robot removed is robot-white in the image, between the carpet's
  // green and the lines' white: the robot's own pixels, where no line shows.
  const Image image = render_scene(with, RenderOptions{true, 1});
  const Image bare = render_scene(without, RenderOptions{true, 1});
  int removed = 0, robot_pixels = 0;
  for (const TruthPiece& piece : open.lines) {
    for (const TruthSample& s : piece.samples) {
      bool kept = false;
      for (const TruthPiece& other : hidden.lines) {
        for (const TruthSample& t : other.samples)
          kept = kept || (std::abs(t.u - s.u) < 1.5 && std::abs(t.v - s.v) < 1.5);
      }
      if (kept) continue;
      ++removed;
      const int u = static_cast<int>(std::lround(s.u)), v = static_cast<int>(std::lround(s.v));
      const std::uint8_t* p = image.row(v) + 3 * u;
      const std::uint8_t* q = bare.row(v) + 3 * u;
      robot_pixels += (p[0] != q[0] || p[1] != q[1] || p[2] != q[2]) || p[0] >= 225;
    }
  }
  EXPECT_GT(removed, 3);
  EXPECT_GE(robot_pixels, removed * 9 / 10);
}

// Families that change pixel values only: applied, the image changes and the truth does not.
TEST(Variation, PixelFamiliesChangeTheImageNotTheTruth) {
  const char* families[] = {"stripes",        "dim",         "white_balance", "vignetting",  "gradient", "sun_bands",
                            "gaussian_noise", "salt_pepper", "defocus",       "motion_blur", "jpeg"};
  const Scene plain = varied(fixed_camera(only({})), 31);
  const Image plain_image = render_scene(plain);
  const GroundTruth plain_truth = ground_truth(plain);
  for (const char* family : families) {
    VariationSpec spec = fixed_camera(only({family}));
    if (std::string(family) == "sun_bands") set_range(spec, "sun_bands", "period_m", 1, 1);
    const Scene scene = varied(spec, 31);
    ASSERT_TRUE(scene.variation->applied(family));
    EXPECT_FALSE(same(render_scene(scene), plain_image)) << family;
    const GroundTruth truth = ground_truth(scene);
    EXPECT_EQ(truth.visible_line_length(), plain_truth.visible_line_length()) << family;
  }
}

TEST(Variation, SaltAndPepperSetsAboutItsShareOfPixelsToBlackOrWhite) {
  VariationSpec spec = fixed_camera(only({"salt_pepper"}));
  set_range(spec, "salt_pepper", "fraction", 0.02, 0.02);
  const Scene scene = varied(spec, 41);
  Scene clean = scene;
  clean.variation->families[static_cast<std::size_t>(VariationSpec::family_index("salt_pepper"))].applied = false;
  const Image a = render_scene(scene), b = render_scene(clean);
  int changed = 0, extreme = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const std::uint8_t* p = a.row(y) + 3 * x;
      const std::uint8_t* q = b.row(y) + 3 * x;
      if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) continue;
      ++changed;
      extreme += (p[0] == 0 && p[1] == 0 && p[2] == 0) || (p[0] == 255 && p[1] == 255 && p[2] == 255);
    }
  const double share = double(changed) / (a.width() * a.height());
  EXPECT_NEAR(share, 0.02, 0.004);
  EXPECT_EQ(extreme, changed);
  EXPECT_EQ(ground_truth(scene).visible_line_length(), ground_truth(clean).visible_line_length());
}

// Families that hide lines: applied, the truth loses length where they are.
TEST(Variation, OccludersAndWornPaintCutTheTruth) {
  const Scene plain = varied(fixed_camera(only({})), 51);
  const double open = ground_truth(plain).visible_line_length();
  VariationSpec worn = fixed_camera(only({"worn_paint"}));
  set_range(worn, "worn_paint", "wear", 0.6, 0.6);
  const Scene worn_scene = varied(worn, 51);
  EXPECT_LT(ground_truth(worn_scene).visible_line_length(), open * 0.9);
  EXPECT_LT(sample_count(ground_truth(worn_scene)), sample_count(ground_truth(plain)) * 9 / 10);
  VariationSpec legs = fixed_camera(only({"legs"}));
  set_range(legs, "legs", "people", 2, 2);
  set_range(legs, "legs", "distance_m", 2.9, 2.9);
  const Scene people = varied(legs, 52);
  EXPECT_EQ(people.robots.size(), 4u);  // two legs each
  Scene nobody = people;
  nobody.robots.clear();
  EXPECT_LT(sample_count(ground_truth(people)), sample_count(ground_truth(nobody)));
  VariationSpec ball = fixed_camera(only({"ball"}));
  set_range(ball, "ball", "distance_m", 3, 3);
  const Scene ball_scene = varied(ball, 53);
  ASSERT_TRUE(ball_scene.ball.has_value());
  EXPECT_NEAR(std::hypot(ball_scene.ball->centre.x + 3, ball_scene.ball->centre.y), 3, 1e-9);
}

TEST(Variation, GoalNetsAreDrawnAndHideOnlyWhatTheirStringsCover) {
  // Behind the own goal, looking at its net and the field beyond it.
  VariationSpec spec = fixed_camera(only({"goal_nets"}), 0.8, 15, 90);
  const RobotPose pose{-11.9, 0, 0};
  const Scene with = varied(spec, 61, 320, 200, pose);
  Scene without = with;
  without.variation->families[static_cast<std::size_t>(VariationSpec::family_index("goal_nets"))].applied = false;
  EXPECT_FALSE(same(render_scene(with), render_scene(without)));
  const double seen = ground_truth(with).visible_line_length(), open = ground_truth(without).visible_line_length();
  EXPECT_LT(seen, open);        // some samples lie behind a string
  EXPECT_GT(seen, open * 0.5);  // most show through the gaps
}

TEST(Variation, DistortionIsKeptMonotonicAndTheTruthFollowsIt) {
  VariationSpec spec = fixed_camera(only({"distortion"}), 1.0, 30, 120);
  set_range(spec, "distortion", "k1", -0.5, -0.5);  // folds a 120-degree image: must be halved
  set_range(spec, "distortion", "k2", 0, 0);
  const Scene scene = varied(spec, 71);
  const double k1 = scene.camera.intrinsics().k1;
  EXPECT_LT(k1, 0);
  EXPECT_GT(k1, -0.5);
  // Every truth sample projects where the camera puts its ground point.
  const GroundTruth truth = ground_truth(scene);
  ASSERT_FALSE(truth.lines.empty());
  for (const TruthPiece& piece : truth.lines) {
    for (const TruthSample& s : piece.samples) {
      const auto ground = scene.camera.pixel_to_ground(scene.pose, {s.u, s.v});
      ASSERT_TRUE(ground.has_value());
      const Projection back = scene.camera.project(scene.pose, *ground);
      EXPECT_NEAR(back.pixel.u, s.u, 1e-6);
      EXPECT_NEAR(back.pixel.v, s.v, 1e-6);
    }
  }
}

// The suite file's distribution is the one drawn from, and the loader refuses gaps.
TEST(Variation, TheSuiteFileWritesTheDistribution) {
  const config::SuiteSpec suite = config::load_suite(std::string(FIELDLINE_BENCH_DIR) + "/randomised_suite.yaml");
  ASSERT_EQ(suite.splits.size(), 2u);
  EXPECT_EQ(suite.splits[0].name, "tuning");
  EXPECT_EQ(suite.splits[0].first_seed, 1000u);
  EXPECT_EQ(suite.splits[0].last_seed, 1199u);
  EXPECT_EQ(suite.splits[1].name, "held_out");
  EXPECT_EQ(suite.splits[1].first_seed, 5000u);
  const auto camera = suite.variation.families[static_cast<std::size_t>(VariationSpec::family_index("camera"))];
  EXPECT_EQ(camera.ranges[0], std::make_pair(0.3, 1.2));     // height_m
  EXPECT_EQ(camera.ranges[1], std::make_pair(5.0, 50.0));    // pitch_deg
  EXPECT_EQ(camera.ranges[2], std::make_pair(50.0, 120.0));  // hfov_deg
  EXPECT_EQ(suite.variation.families[static_cast<std::size_t>(VariationSpec::family_index("sun_bands"))].probability,
            0.3);
  // A file with other ranges draws from them.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("fieldline_variation_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ifstream in(std::string(FIELDLINE_BENCH_DIR) + "/randomised_quick.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string camera_line = "camera: ../data/cameras/msl_front.yaml";
  text.replace(text.find(camera_line), camera_line.size(),
               "camera: " + std::string(FIELDLINE_BENCH_DIR) + "/../data/cameras/msl_front.yaml");
  const auto write = [&](const std::string& name, const std::string& body) {
    std::ofstream(dir / name) << body;
    return (dir / name).string();
  };
  std::string low = text;
  const std::string height = "height_m: [0.3, 1.2]";
  low.replace(low.find(height), height.size(), "height_m: [0.31, 0.31]");
  const config::SuiteSpec changed = config::load_suite(write("low.yaml", low));
  EXPECT_DOUBLE_EQ(draw_variation(changed.variation, 5).value("camera", "height_m"), 0.31);
  // A family left out, and a range beyond the limits, are refused with the key named.
  std::string missing = text;
  missing.erase(missing.find("  ball: {"),
                missing.find('\n', missing.find("  ball: {")) - missing.find("  ball: {") + 1);
  try {
    config::load_suite(write("missing.yaml", missing));
    ADD_FAILURE() << "a missing family was accepted";
  } catch (const config::ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("randomised.ball"), std::string::npos) << error.what();
  }
  std::string blur = text;
  const std::string defocus = "radius_px: [0.5, 2.5]";
  blur.replace(blur.find(defocus), defocus.size(), "radius_px: [0.5, 5]");
  try {
    config::load_suite(write("blur.yaml", blur));
    ADD_FAILURE() << "a blur beyond the scorer's margin was accepted";
  } catch (const config::ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("defocus.radius_px"), std::string::npos) << error.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fieldline
