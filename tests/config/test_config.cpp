// fieldline::config: the loaders robot code uses, on files written the way their tools write them.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/detector_config.hpp"
#include "fieldline/config/result_json.hpp"
#include "fieldline/config/scene_files.hpp"
#include "fieldline/config/sequence_files.hpp"
#include "fieldline/config/truth_json.hpp"
#include "fieldline/truth/renderer.hpp"
#include "yaml_reading.hpp"  // src/config: yaml::one_line

namespace fieldline {
namespace {

const std::string kData = FIELDLINE_CONFIG_TEST_DATA;

class ConfigFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("fieldline_config_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  // The message of the ConfigError that `load` throws (empty when it throws none).
  template <typename Load>
  static std::string error_of(Load load) {
    try {
      load();
    } catch (const config::ConfigError& error) {
      return error.what();
    }
    return "";
  }
  std::filesystem::path dir_;
};

TEST_F(ConfigFiles, OpenCvCalibrationYamlAsFileStorageWritesIt) {
  const PinholeCamera camera = config::load_pinhole_camera(kData + "/opencv_calibration.yaml");
  const PinholeIntrinsics& k = camera.intrinsics();
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 480);
  EXPECT_DOUBLE_EQ(k.fx, 5.3591573396163199e+02);
  EXPECT_DOUBLE_EQ(k.fy, 5.3619210205077112e+02);
  EXPECT_DOUBLE_EQ(k.cx, 3.4228315473308373e+02);
  EXPECT_DOUBLE_EQ(k.cy, 2.3557082909788173e+02);
  EXPECT_DOUBLE_EQ(k.k1, -2.6637260909660682e-01);
  EXPECT_DOUBLE_EQ(k.k2, -3.8588898922304653e-02);
  EXPECT_DOUBLE_EQ(k.p1, 1.7831947042852964e-03);
  EXPECT_DOUBLE_EQ(k.p2, -2.8122100441115472e-04);
  EXPECT_DOUBLE_EQ(k.k3, 2.3839153080878486e-01);
  EXPECT_DOUBLE_EQ(camera.mount().height, 0.55);
  EXPECT_DOUBLE_EQ(camera.mount().pitch, 0.42);
  EXPECT_DOUBLE_EQ(camera.mount().x_offset, 0.05);
}

TEST_F(ConfigFiles, RosCameraInfoWithTheMountFromItsOwnFile) {
  const PinholeCamera camera = config::load_pinhole_camera(kData + "/camera_with_ros_intrinsics.yaml");
  const PinholeIntrinsics& k = camera.intrinsics();
  EXPECT_EQ(k.width, 640);
  EXPECT_DOUBLE_EQ(k.fx, 414.868663);
  EXPECT_DOUBLE_EQ(k.fy, 415.156735);
  EXPECT_DOUBLE_EQ(k.cx, 325.941939);
  EXPECT_DOUBLE_EQ(k.cy, 246.123248);
  EXPECT_DOUBLE_EQ(k.k1, -0.326515);
  EXPECT_DOUBLE_EQ(k.p1, 0.000716);
  EXPECT_DOUBLE_EQ(k.k3, 0.0);
  EXPECT_DOUBLE_EQ(camera.mount().height, 0.48);
  EXPECT_DOUBLE_EQ(camera.mount().pitch, 0.61);
  EXPECT_DOUBLE_EQ(camera.mount().x_offset, 0.02);
  EXPECT_DOUBLE_EQ(camera.mount().roll, 0.0);  // not in the mount file: the default
  // The intrinsics alone, and the mount alone.
  EXPECT_DOUBLE_EQ(config::load_pinhole_intrinsics(kData + "/ros_camera_info.yaml").fx, 414.868663);
  EXPECT_DOUBLE_EQ(config::load_camera_mount(kData + "/robot_mount.yaml").pitch, 0.61);
}

TEST_F(ConfigFiles, CalibrationWithoutAMountIsRefusedNotDefaulted) {
  const std::string message = error_of([&] { config::load_pinhole_camera(kData + "/ros_camera_info.yaml"); });
  EXPECT_NE(message.find("ros_camera_info.yaml: mount: missing"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST_F(ConfigFiles, DistortionTermsFieldlineCannotModelAreRefused) {
  std::ifstream ros(kData + "/ros_camera_info.yaml");
  std::string text((std::istreambuf_iterator<char>(ros)), std::istreambuf_iterator<char>());
  text += "mount: {height: 0.5, pitch: 0.5}\n";
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string changed = text;
    changed.replace(changed.find(from), from.size(), to);
    return write("changed.yaml", changed);
  };
  EXPECT_EQ(error_of([&] { config::load_pinhole_camera(with("plumb_bob", "plumb_bob")); }), "");
  EXPECT_NE(error_of([&] {
              config::load_pinhole_camera(with("plumb_bob", "equidistant"));
            }).find("distortion_model: 'equidistant' is not supported"),
            std::string::npos);
  const std::string rational = with("cols: 5\n  data: [-0.326515, 0.104372, 0.000716, -0.000296, 0]",
                                    "cols: 8\n  data: [-0.326515, 0.104372, 0.000716, -0.000296, 0, 0.5, 0, 0]");
  EXPECT_NE(error_of([&] { config::load_pinhole_camera(rational); }).find("coefficient 5 is not zero"),
            std::string::npos);
  const std::string zeros = with("cols: 5\n  data: [-0.326515, 0.104372, 0.000716, -0.000296, 0]",
                                 "cols: 8\n  data: [-0.326515, 0.104372, 0.000716, -0.000296, 0, 0, 0, 0]");
  EXPECT_EQ(error_of([&] { config::load_pinhole_camera(zeros); }), "");
  EXPECT_NE(error_of([&] { config::load_pinhole_camera(with("0, 0, 1]", "0, 0, 2]")); }).find("camera_matrix"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              config::load_pinhole_camera(with("data: [414.868663, 0, 325.941939, 0,", "data: [414.868663, 0,"));
            }).find("camera_matrix.data: expected rows x cols numbers"),
            std::string::npos);
}

TEST_F(ConfigFiles, AFieldlineFileMayReferToACalibrationButNotToAnotherFieldlineFile) {
  const std::string loop = write("loop.yaml", "type: pinhole\nintrinsics: loop.yaml\n");
  EXPECT_NE(error_of([&] { config::load_pinhole_camera(loop); }).find("is not an OpenCV or ROS calibration file"),
            std::string::npos);
  std::filesystem::copy_file(kData + "/opencv_calibration.yaml", dir_ / "calibration.yaml");
  const std::string both = write("both.yaml", "intrinsics: calibration.yaml\nfx: 500\n");
  EXPECT_NE(error_of([&] { config::load_pinhole_camera(both); }).find("not both"), std::string::npos);
  const std::string good = write("good.yaml", "intrinsics: calibration.yaml\nmount: {height: 0.9, pitch: 0.3}\n");
  const PinholeCamera camera = config::load_pinhole_camera(good);
  EXPECT_DOUBLE_EQ(camera.intrinsics().fx, 5.3591573396163199e+02);
  EXPECT_DOUBLE_EQ(camera.mount().height, 0.9);
}

TEST_F(ConfigFiles, AReferencedFileNameWithANewlineGivesAOneLineMessage) {
  // Found by fuzz_camera_field_yaml: the name of a file the camera file refers to is echoed in
  // the loader's message ("<name>: cannot open the file"); a newline in it is escaped.
  const std::string camera =
      write("camera.yaml", "fx: 500\nfy: 500\ncx: 320\ncy: 240\nwidth: 640\nheight: 480\nmount: \"bad\\nname.yaml\"\n");
  const std::string message = error_of([&] { config::load_pinhole_camera(camera); });
  EXPECT_NE(message.find("bad\\nname.yaml"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(std::string(config::ConfigError("a\tb\x01").what()), "a\\tb\\x01");
}

TEST(ConfigError, UnicodeLineBreaksAndBytesThatAreNotUtf8AreEscapedAndACutKeepsWholeCharacters) {
  // NEL (U+0085) and the line and paragraph separators (U+2028, U+2029) end a line in some log
  // viewers; the other C1 controls are escaped with them. A backslash is kept, so escaping an
  // escaped message again changes nothing.
  const std::string breaks =
      "a\xC2\x85"
      "b\xE2\x80\xA8"
      "c\xE2\x80\xA9"
      "d\xC2\x9B"
      "e";
  const std::string escaped = config::ConfigError(breaks).what();
  EXPECT_EQ(escaped, "a\\u0085b\\u2028c\\u2029d\\u009be");
  EXPECT_EQ(std::string(config::ConfigError(escaped).what()), escaped);
  // Other multi-byte characters pass: a no-break space (C2 A0), an en dash (E2 80 93).
  EXPECT_EQ(std::string(config::ConfigError("x\xC2\xA0y\xE2\x80\x93z").what()), "x\xC2\xA0y\xE2\x80\x93z");
  // A cut at three characters counts "\xC3\xA9" (e acute) as one and never splits it.
  EXPECT_EQ(config::yaml::one_line("\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9", 3), "\xC3\xA9\xC3\xA9\xC3\xA9...");
  EXPECT_EQ(config::without_control_characters("C:\\dir\\n.yaml"), "C:\\dir\\n.yaml");
  // Bytes that are not UTF-8 are escaped and counted one by one: a Latin-1 NEL, a lone
  // continuation byte, a cut sequence, an overlong form, a surrogate. So a cap holds for any bytes.
  EXPECT_EQ(std::string(config::ConfigError("a\x85"
                                            "b\x80"
                                            "c\xC3"
                                            "d\xC0\xAF"
                                            "e\xED\xA0\x80")
                            .what()),
            "a\\x85b\\x80c\\xc3d\\xc0\\xafe\\xed\\xa0\\x80");
  EXPECT_EQ(config::yaml::one_line(std::string(8192, '\x80'), 3), "\\x80\\x80\\x80...");
  EXPECT_EQ(config::yaml::one_line("\xF0\x9F\x99\x82!", 1), "\xF0\x9F\x99\x82...");  // a four-byte character
}

TEST_F(ConfigFiles, AMountPathOfAnyLengthGivesAMessageOfBoundedLength) {
  // Found by fuzz_camera_field_yaml: a camera file's `mount:` names a file beside it, and a 6,000
  // character name that does not exist was echoed whole ("PATH: cannot open the file", 6.7 KB).
  // The path is cut at kMaxPathCharacters and the problem still shows; every message is cut at
  // kMaxMessageCharacters, an escape counting as one.
  const std::string camera = write("camera.yaml",
                                   "type: pinhole\nwidth: 640\nheight: 480\nfx: 500\nfy: 500\ncx: 320\n"
                                   "cy: 240\nmount: \"" +
                                       std::string(6000, 'm') + "\"\n");
  const std::string message = error_of([&] { config::load_pinhole_camera(camera); });
  EXPECT_NE(message.find(": cannot open the file"), std::string::npos) << message.substr(0, 200);
  EXPECT_NE(message.find("mmm..."), std::string::npos) << message.substr(0, 200);
  EXPECT_LT(message.size(), dir_.string().size() + config::yaml::kMaxPathCharacters + 100);
  const std::string long_message = config::ConfigError(std::string(5000, '\x85')).what();
  EXPECT_EQ(long_message, [] {
    std::string cut;
    for (std::size_t i = 0; i < config::ConfigError::kMaxMessageCharacters; ++i) cut += "\\x85";
    return cut + "...";
  }());
}

TEST_F(ConfigFiles, TunedParamsYamlRoundTripsThroughTheLibrary) {
  config::DetectorConfig tuned;
  tuned.robust.stripes.noise_factor = 3.25;
  tuned.robust.grouping.min_support = 6;
  tuned.robust.boundary.enabled = false;
  const std::string path = write("tuned.yaml", config::params_to_yaml(tuned));
  config::DetectorConfig loaded;
  config::apply_config_file(path, loaded);
  EXPECT_EQ(config::params_to_json(loaded), config::params_to_json(tuned));
  EXPECT_DOUBLE_EQ(loaded.robust.stripes.noise_factor, 3.25);
  EXPECT_EQ(loaded.robust.grouping.min_support, 6);
  EXPECT_FALSE(loaded.robust.boundary.enabled);
}

TEST_F(ConfigFiles, SequenceJsonRoundTrips) {
  config::SequenceFile sequence;
  sequence.field = "spl";
  sequence.frame_rate = 25;
  sequence.camera = PinholeCamera(PinholeIntrinsics{}, CameraMount{});
  sequence.odometry_noise = OdometryNoise{};
  sequence.steps.push_back({0, 0.0, "step_0000.png", RobotPose{1, 2, 0.5}, Odometry{}, false});
  sequence.steps.push_back({1, 0.04, "step_0001.png", RobotPose{1.1, 2, 0.55}, Odometry{0.1, 0, 0.05}, true});
  sequence.steps.push_back({2, 0.08, "step_0002.png", std::nullopt, Odometry{0.1, 0.01, 0}, false});
  sequence.kidnap_frames = {1};
  const std::string path = write("sequence.json", config::sequence_to_json(sequence).dump());
  const config::SequenceFile loaded = config::load_sequence_file(path);
  EXPECT_EQ(loaded.field, "spl");
  EXPECT_DOUBLE_EQ(loaded.frame_rate, 25);
  ASSERT_TRUE(loaded.camera.has_value());
  ASSERT_TRUE(loaded.odometry_noise.has_value());
  ASSERT_EQ(loaded.steps.size(), 3u);
  EXPECT_EQ(loaded.steps[1].image, (dir_ / "step_0001.png").string());  // resolved against the folder
  EXPECT_DOUBLE_EQ(loaded.steps[1].time, 0.04);
  EXPECT_DOUBLE_EQ(loaded.steps[1].pose->x, 1.1);
  EXPECT_DOUBLE_EQ(loaded.steps[1].odometry.dtheta, 0.05);
  EXPECT_TRUE(loaded.steps[1].kidnapped);
  EXPECT_FALSE(loaded.steps[2].pose.has_value());
  EXPECT_EQ(loaded.kidnap_frames, std::vector<int>{1});
  // Without the list, the steps' flags give the kidnaps.
  nlohmann::json without = config::sequence_to_json(sequence);
  without.erase("kidnap_frames");
  EXPECT_EQ(config::load_sequence_file(write("flags.json", without.dump())).kidnap_frames, std::vector<int>{1});
}

TEST_F(ConfigFiles, SceneTruthRoundTrips) {
  const FieldModel field = config::load_field("msl");
  const PinholeCamera camera(PinholeIntrinsics{}, CameraMount{});
  const Scene scene = make_scene(field, camera, RobotPose{-2, 1, 0.3}, Look::hard, 7);
  const GroundTruth truth = ground_truth(scene);
  const nlohmann::json json = config::scene_to_json(scene, truth, "a.png", "msl");
  EXPECT_EQ(json["look"], "hard");
  EXPECT_EQ(json["robots"].size(), scene.robots.size());
  const GroundTruth back = config::truth_from_json(json, "a.truth.json");
  ASSERT_EQ(back.lines.size(), truth.lines.size());
  ASSERT_FALSE(truth.lines.empty());
  EXPECT_EQ(back.lines[0].line, truth.lines[0].line);
  EXPECT_NEAR(back.lines[0].samples[0].u, truth.lines[0].samples[0].u, 1e-3);  // written to 1/1000 px
  EXPECT_DOUBLE_EQ(config::camera_from_json(json["camera"], "a").intrinsics().fx, camera.intrinsics().fx);
}

TEST_F(ConfigFiles, SceneTruthFeaturesRoundTrip) {
  // 4 m behind the centre circle: its ellipse and intersections are in the truth, and read back.
  const Scene scene = make_scene(config::load_field("msl"), PinholeCamera(PinholeIntrinsics{}, CameraMount{}),
                                 RobotPose{-4, 0.3, 0}, Look::clean, 3);
  const GroundTruth truth = ground_truth(scene);
  ASSERT_FALSE(truth.features.ellipses.empty());
  ASSERT_FALSE(truth.features.intersections.empty());
  const GroundTruth back = config::truth_from_json(config::scene_to_json(scene, truth, "a.png", "msl"), "a");
  ASSERT_EQ(back.features.intersections.size(), truth.features.intersections.size());
  for (std::size_t i = 0; i < truth.features.intersections.size(); ++i) {
    const TruthIntersection &a = truth.features.intersections[i], &b = back.features.intersections[i];
    EXPECT_NEAR(b.u, a.u, 1e-3);
    EXPECT_NEAR(b.v, a.v, 1e-3);
    EXPECT_EQ(b.type, a.type);
    EXPECT_EQ(b.first, a.first);
    EXPECT_EQ(b.second, a.second);
    EXPECT_EQ(b.complete, a.complete);
  }
  ASSERT_EQ(back.features.ellipses.size(), truth.features.ellipses.size());
  const TruthEllipse &a = truth.features.ellipses[0], &b = back.features.ellipses[0];
  EXPECT_EQ(b.arc, a.arc);
  EXPECT_NEAR(b.ellipse.centre.x, a.ellipse.centre.x, 1e-3);
  EXPECT_NEAR(b.ellipse.semi_minor, a.ellipse.semi_minor, 1e-3);
  EXPECT_NEAR(b.ellipse.angle, a.ellipse.angle, 1e-4);
  EXPECT_NEAR(b.visible_fraction, a.visible_fraction, 1e-3);
  // Every type is read back by its name, and a name of no type is named in the truth file's words.
  std::set<IntersectionType> types;
  for (const TruthIntersection& x : back.features.intersections) types.insert(x.type);
  EXPECT_EQ(types.size(), 3u);
  nlohmann::json bad = config::scene_to_json(scene, truth, "a.png", "msl");
  bad["features"]["intersections"][0]["type"] = "Y";
  EXPECT_EQ(error_of([&] { config::truth_from_json(bad, "a"); }), "a: a true intersection's 'type' must be L, T or X");
}

TEST_F(ConfigFiles, DetectedFeaturesRoundTripThroughTheResultJson) {
  RobustResult result;
  result.width = 640;
  result.height = 480;
  RobustSegment chord;
  chord.circle = 0;
  result.segments = {RobustSegment{}, chord};
  FieldEllipse e;
  e.centre = {320.25, 140.5};
  e.semi_major = 200.125;
  e.semi_minor = 40.5;
  e.angle = 0.25;
  e.rms_px = 0.4;
  e.points = 90;
  e.chords = 1;
  e.arc_bins = (std::uint64_t{1} << 36) - 1 - 6;  // every bin but 1 and 2
  result.features.ellipses.push_back(e);
  FieldIntersection x;
  x.at = {100.5, 200.25};
  x.type = IntersectionType::t_junction;
  x.first = 3;
  x.second = 1;
  x.angle_deg = 72.5;
  result.features.intersections.push_back(x);
  x.type = IntersectionType::x_crossing;
  result.features.intersections.push_back(x);
  const nlohmann::json json = nlohmann::json::parse(
      config::json_text(config::result_to_json("a.png", config::DetectorConfig{}, result)));  // through text
  EXPECT_FALSE(json["segments"][0].contains("circle"));
  EXPECT_EQ(json["segments"][1]["circle"], 0);
  EXPECT_DOUBLE_EQ(json["features"]["ellipses"][0]["coverage"].get<double>(), 0.9444);  // 34 / 36, to 4 digits
  const FieldFeatures back = config::features_from_json(json, "a.json");
  ASSERT_EQ(back.ellipses.size(), 1u);
  EXPECT_DOUBLE_EQ(back.ellipses[0].centre.x, 320.25);
  EXPECT_DOUBLE_EQ(back.ellipses[0].centre.y, 140.5);
  EXPECT_DOUBLE_EQ(back.ellipses[0].semi_major, 200.13);  // pixels to 0.01
  EXPECT_DOUBLE_EQ(back.ellipses[0].semi_minor, 40.5);
  EXPECT_NEAR(back.ellipses[0].angle, 0.25, 1e-4);  // written in degrees to 0.01
  EXPECT_EQ(back.ellipses[0].points, 90);
  EXPECT_EQ(back.ellipses[0].chords, 1);
  EXPECT_EQ(back.ellipses[0].arc_bins, e.arc_bins);
  ASSERT_EQ(back.intersections.size(), 2u);
  EXPECT_EQ(back.intersections[0].type, IntersectionType::t_junction);
  EXPECT_EQ(back.intersections[1].type, IntersectionType::x_crossing);
  EXPECT_DOUBLE_EQ(back.intersections[0].at.x, 100.5);
  EXPECT_DOUBLE_EQ(back.intersections[0].at.y, 200.25);
  EXPECT_EQ(back.intersections[0].first, 3);
  EXPECT_EQ(back.intersections[0].second, 1);
  EXPECT_DOUBLE_EQ(back.intersections[0].angle_deg, 72.5);
  // A bad type is named.
  nlohmann::json bad = json;
  bad["features"]["intersections"][0]["type"] = "Y";
  EXPECT_EQ(error_of([&] { config::features_from_json(bad, "a.json"); }),
            "a.json: features: an intersection's 'type' is not L, T or X");
}

}  // namespace
}  // namespace fieldline
