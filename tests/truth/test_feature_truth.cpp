// The renderer's feature truth (src/truth/feature_truth.cpp) for poses whose projection is done by
// hand, and the feature scorer (src/truth/feature_scoring.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include "fieldline/truth/feature_scoring.hpp"
#include "fieldline/truth/renderer.hpp"

namespace fieldline {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A camera 2 m up looking straight down (pitch pi/2), f = 500 px, 640x480, no distortion: a ground
// point (dx, dy) metres from the robot (x forward, y left) appears at
// u = 319.5 - 500 dy / 2, v = 239.5 - 500 dx / 2 (the image's top is the robot's front).
Scene top_down(double x, double y) {
  CameraMount mount;
  mount.height = 2.0;
  mount.pitch = kPi / 2;
  // The SPL field: 9 x 6 m, lines 0.05 m, centre circle radius 0.75 m.
  Scene scene =
      make_scene(field_preset("spl"), PinholeCamera(PinholeIntrinsics{}, mount), RobotPose{x, y, 0}, Look::clean, 0);
  scene.goals = false;
  return scene;
}

double u_of(double dy) { return 319.5 - 500 * dy / 2; }
double v_of(double dx) { return 239.5 - 500 * dx / 2; }

TEST(FeatureTruth, HalfwayLineMeetsTheTouchLineInAT) {
  // From (0, 2.5): the view spans 1.28 m left and right and 0.96 m ahead and behind, so the only
  // junction in it is the halfway line's end on the left touch line, (0, 3).
  const GroundTruth truth = ground_truth(top_down(0, 2.5));
  ASSERT_EQ(truth.features.intersections.size(), 1u);
  const TruthIntersection& t = truth.features.intersections[0];
  EXPECT_EQ(t.type, IntersectionType::t_junction);
  EXPECT_EQ(t.first, "halfway line");  // the stem
  EXPECT_EQ(t.second, "touch line left");
  EXPECT_NEAR(t.u, u_of(0.5), 1e-6);  // 194.5
  EXPECT_NEAR(t.v, v_of(0.0), 1e-6);  // 239.5
  EXPECT_TRUE(t.complete);
}

TEST(FeatureTruth, FieldCornerIsAnL) {
  // From (4.0, 2.5): the corner (4.5, 3) at dx = 0.5, dy = 0.5.
  const GroundTruth truth = ground_truth(top_down(4.0, 2.5));
  const TruthIntersection* corner = nullptr;
  for (const TruthIntersection& t : truth.features.intersections)
    if ((t.first == "touch line left" && t.second == "goal line opponent") ||
        (t.second == "touch line left" && t.first == "goal line opponent"))
      corner = &t;
  ASSERT_NE(corner, nullptr);
  EXPECT_EQ(corner->type, IntersectionType::l_corner);
  EXPECT_NEAR(corner->u, u_of(0.5), 1e-6);
  EXPECT_NEAR(corner->v, v_of(0.5), 1e-6);
  EXPECT_TRUE(corner->complete);
}

TEST(FeatureTruth, AnOccludedArmMakesItIncompleteAnOccludedJunctionHidesIt) {
  Scene scene = top_down(0, 2.5);
  BoxObstacle robot;
  robot.centre = {0.25, 3.0};  // over the touch line's arm towards +x, not over the junction
  robot.half_length = robot.half_width = 0.1;
  robot.height = 0.5;
  scene.robots.push_back(robot);
  GroundTruth truth = ground_truth(scene);
  ASSERT_EQ(truth.features.intersections.size(), 1u);
  EXPECT_FALSE(truth.features.intersections[0].complete);
  scene.robots[0].centre = {0.0, 3.0};  // on the junction
  truth = ground_truth(scene);
  EXPECT_TRUE(truth.features.intersections.empty());
}

TEST(FeatureTruth, CentreCircleFromAboveIsACircle) {
  // From (0, 0.5): the circle's centre is at dy = -0.5, its image radius 500 x 0.75 / 2 px.
  const GroundTruth truth = ground_truth(top_down(0, 0.5));
  const TruthEllipse* circle = nullptr;
  for (const TruthEllipse& e : truth.features.ellipses)
    if (e.arc == "centre circle") circle = &e;
  ASSERT_NE(circle, nullptr);
  EXPECT_NEAR(circle->ellipse.centre.x, u_of(-0.5), 1e-6);
  EXPECT_NEAR(circle->ellipse.centre.y, v_of(0), 1e-6);
  EXPECT_NEAR(circle->ellipse.semi_major, 187.5, 1e-6);
  EXPECT_NEAR(circle->ellipse.semi_minor, 187.5, 1e-6);
  EXPECT_DOUBLE_EQ(circle->visible_fraction, 1.0);
}

TEST(FeatureTruth, CircleBehindTheCameraHasNoEllipse) {
  // Looking out of the field from the left touch line: the circle is partly behind the camera.
  Scene scene = top_down(0, 2.5);
  CameraMount mount;
  mount.height = 0.5;
  mount.pitch = 0.2;
  scene.camera = PinholeCamera(PinholeIntrinsics{}, mount);
  scene.pose = {0, 0.2, kPi / 2};
  const GroundTruth truth = ground_truth(scene);
  for (const TruthEllipse& e : truth.features.ellipses) EXPECT_NE(e.arc, "centre circle");
}

TEST(FeatureScoring, HitsWrongTypesIgnoredAndMisses) {
  GroundTruth truth;
  truth.width = 640;
  truth.height = 480;
  TruthIntersection t;
  t.u = 100, t.v = 100, t.type = IntersectionType::t_junction, t.complete = true;
  truth.features.intersections.push_back(t);
  t.u = 300, t.v = 100, t.type = IntersectionType::l_corner, t.complete = true;
  truth.features.intersections.push_back(t);
  t.u = 500, t.v = 100, t.type = IntersectionType::l_corner, t.complete = false;
  truth.features.intersections.push_back(t);
  t.u = 100, t.v = 400, t.type = IntersectionType::l_corner, t.complete = true;  // missed
  truth.features.intersections.push_back(t);
  FieldFeatures detected;
  FieldIntersection d;
  d.at = {103, 104}, d.type = IntersectionType::t_junction;  // hit, 5 px off
  detected.intersections.push_back(d);
  d.at = {300, 110}, d.type = IntersectionType::t_junction;  // wrong type
  detected.intersections.push_back(d);
  d.at = {505, 100}, d.type = IntersectionType::t_junction;  // on an incomplete one: ignored
  detected.intersections.push_back(d);
  d.at = {400, 300}, d.type = IntersectionType::x_crossing;  // nowhere near: false
  detected.intersections.push_back(d);
  const FeatureScore score = score_features(truth, detected);  // radius 0.025 x 640 = 16 px
  EXPECT_EQ(score.true_intersections, 3);
  EXPECT_EQ(score.detected_intersections, 4);
  EXPECT_EQ(score.intersection_hits, 1);
  EXPECT_EQ(score.wrong_type, 1);
  EXPECT_EQ(score.ignored_intersections, 1);
  EXPECT_DOUBLE_EQ(score.intersection_precision(), 1.0 / 3);
  EXPECT_DOUBLE_EQ(score.intersection_recall(), 1.0 / 3);
  EXPECT_DOUBLE_EQ(score.intersection_error(), 5.0);
}

TEST(FeatureScoring, EllipseCentreAndAxisErrors) {
  GroundTruth truth;
  truth.width = 640;
  truth.height = 480;
  TruthEllipse circle;
  circle.arc = "centre circle";
  circle.ellipse.centre = {320, 200};
  circle.ellipse.semi_major = 200;
  circle.ellipse.semi_minor = 50;
  circle.visible_fraction = 0.8;
  truth.features.ellipses.push_back(circle);
  FieldFeatures detected;
  FieldEllipse e = circle.ellipse;
  e.centre = {323, 204};  // 5 px off
  e.semi_major = 206;     // 6 px
  e.semi_minor = 48;      // 2 px
  detected.ellipses.push_back(e);
  e.centre = {100, 400};  // a false one
  detected.ellipses.push_back(e);
  FeatureScore score = score_features(truth, detected);
  EXPECT_EQ(score.true_ellipses, 1);
  EXPECT_EQ(score.ellipse_hits, 1);
  EXPECT_DOUBLE_EQ(score.ellipse_precision(), 0.5);
  EXPECT_DOUBLE_EQ(score.ellipse_recall(), 1.0);
  EXPECT_DOUBLE_EQ(score.centre_error(), 5.0);
  EXPECT_DOUBLE_EQ(score.axis_error(), 4.0);
  // Barely visible: not required, and finding it is not false either.
  truth.features.ellipses[0].visible_fraction = 0.1;
  score = score_features(truth, detected);
  EXPECT_EQ(score.true_ellipses, 0);
  EXPECT_EQ(score.ignored_ellipses, 1);
  EXPECT_DOUBLE_EQ(score.ellipse_precision(), 0.0);
}

}  // namespace
}  // namespace fieldline
