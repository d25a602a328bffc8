// include/fieldline/opencv.hpp: cv::Mat to ImageView, type and stride checked, and detection on
// the view equals detection on the same pixels through a plain ImageView.

#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "fieldline/opencv.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "fieldline/truth/suite.hpp"
#include "support/synthetic.hpp"

namespace fieldline {
namespace {

// A rendered suite scene (rgb8, 320x200).
Image scene() {
  PinholeIntrinsics k;
  k.fx = k.fy = 320;
  CameraMount mount;
  mount.height = 0.75;
  mount.pitch = 0.349;
  const PinholeCamera camera = PinholeCamera(k, mount).resized(320, 200);
  const SuiteScene s = random_scene(field_preset("msl"), camera, Look::noisy, suite_scene_seed(5, 1, 0), 100);
  return render_scene(s.scene);
}

// A deep copy of `image`'s pixels in a Mat of `type`.
cv::Mat mat_of(const Image& image, int type) {
  cv::Mat mat(image.height(), image.width(), type);
  for (int y = 0; y < image.height(); ++y)
    std::memcpy(mat.ptr(y), image.row(y), static_cast<std::size_t>(image.stride()));
  return mat;
}

void expect_same_segments(const ImageView& a, const ImageView& b) {
  RobustDetector robust;
  RobustResult ra, rb;
  robust.detect(a, ra);
  robust.detect(b, rb);
  ASSERT_EQ(ra.segments.size(), rb.segments.size());
  EXPECT_FALSE(ra.segments.empty());
  for (std::size_t i = 0; i < ra.segments.size(); ++i) {
    EXPECT_EQ(ra.segments[i].start.x, rb.segments[i].start.x);
    EXPECT_EQ(ra.segments[i].start.y, rb.segments[i].start.y);
    EXPECT_EQ(ra.segments[i].end.x, rb.segments[i].end.x);
    EXPECT_EQ(ra.segments[i].end.y, rb.segments[i].end.y);
    EXPECT_EQ(ra.segments[i].support, rb.segments[i].support);
  }
  EXPECT_EQ(ra.candidates.size(), rb.candidates.size());
  PaperDetector paper;
  PaperResult pa, pb;
  paper.detect(a, pa);
  paper.detect(b, pb);
  EXPECT_EQ(pa.segments, pb.segments);
  EXPECT_EQ(pa.transitions, pb.transitions);
}

// The message of the std::invalid_argument `f` throws ("" if it throws nothing).
template <typename F>
std::string refusal(F f) {
  try {
    f();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(OpenCvAdapter, BgrMatIsBgr8ByDefaultAndRgb8WhenAsked) {
  const Image rgb = scene();
  const Image bgr = test::in_format(rgb, PixelFormat::bgr8);
  const cv::Mat mat = mat_of(bgr, CV_8UC3);
  const ImageView view = view_of(mat);
  EXPECT_EQ(view.format, PixelFormat::bgr8);
  EXPECT_EQ(view.data, mat.data);
  EXPECT_EQ(view.width, 320);
  EXPECT_EQ(view.height, 200);
  EXPECT_EQ(view.stride, 960);
  // The same pixels through a plain view, and the RGB original: identical detections.
  expect_same_segments(view, ImageView::bgr8(bgr.data(), 320, 200));
  expect_same_segments(view, rgb.view());
  // An RGB Mat, told so.
  const cv::Mat rgb_mat = mat_of(rgb, CV_8UC3);
  EXPECT_EQ(view_of(rgb_mat, PixelFormat::rgb8).format, PixelFormat::rgb8);
  expect_same_segments(view_of(rgb_mat, PixelFormat::rgb8), view);
}

TEST(OpenCvAdapter, RoiKeepsTheParentStride) {
  const Image rgb = scene();
  const cv::Mat mat = mat_of(test::in_format(rgb, PixelFormat::bgr8), CV_8UC3);
  const cv::Mat roi = mat(cv::Rect(20, 30, 240, 150));
  const ImageView view = view_of(roi);
  EXPECT_EQ(view.width, 240);
  EXPECT_EQ(view.height, 150);
  EXPECT_EQ(view.stride, 960);  // the parent's row
  EXPECT_EQ(view.data, mat.ptr(30) + 3 * 20);
  // Detection on the ROI equals detection on a packed copy of it.
  const cv::Mat packed = roi.clone();
  ASSERT_EQ(packed.step[0], 720u);
  expect_same_segments(view, ImageView::bgr8(packed.data, 240, 150));
}

TEST(OpenCvAdapter, FourChannelMatsAreBgra8OrRgba8) {
  const Image rgb = scene();
  const cv::Mat bgra = mat_of(test::in_format(rgb, PixelFormat::bgra8), CV_8UC4);
  EXPECT_EQ(view_of(bgra).format, PixelFormat::bgra8);
  EXPECT_EQ(view_of(bgra).stride, 1280);
  expect_same_segments(view_of(bgra), rgb.view());
  const cv::Mat rgba = mat_of(test::in_format(rgb, PixelFormat::rgba8), CV_8UC4);
  expect_same_segments(view_of(rgba, PixelFormat::rgba8), rgb.view());
}

TEST(OpenCvAdapter, TwoChannelMatMustBeToldItsYuvOrder) {
  const Image rgb = scene();
  const Image yuyv = test::in_format(rgb, PixelFormat::yuyv8);
  const cv::Mat mat = mat_of(yuyv, CV_8UC2);
  EXPECT_NE(refusal([&] { view_of(mat); }).find("yuyv8"), std::string::npos);
  const ImageView view = view_of(mat, PixelFormat::yuyv8);
  EXPECT_EQ(view.format, PixelFormat::yuyv8);
  EXPECT_EQ(view.stride, 640);
  expect_same_segments(view, yuyv.view());
  const Image uyvy = test::in_format(rgb, PixelFormat::uyvy8);
  expect_same_segments(view_of(mat_of(uyvy, CV_8UC2), PixelFormat::uyvy8), view);
  // An odd width cannot be 4:2:2.
  const cv::Mat odd = mat(cv::Rect(0, 0, 101, 50));
  EXPECT_NE(refusal([&] { view_of(odd, PixelFormat::yuyv8); }).find("even width"), std::string::npos);
}

TEST(OpenCvAdapter, GreyMat) {
  const Image grey = test::in_format(scene(), PixelFormat::grey8);
  const cv::Mat mat = mat_of(grey, CV_8UC1);
  EXPECT_EQ(view_of(mat).format, PixelFormat::grey8);
  expect_same_segments(view_of(mat), grey.view());
}

TEST(OpenCvAdapter, WrongTypesAreRefusedWithOneLine) {
  const cv::Mat bgr(20, 30, CV_8UC3, cv::Scalar::all(0)), grey(20, 30, CV_8UC1, cv::Scalar::all(0));
  const int sizes[3] = {4, 5, 6};
  const cv::Mat cube(3, sizes, CV_8UC1, cv::Scalar::all(0));
  const cv::Mat deep(20, 30, CV_16UC1), floats(20, 30, CV_32FC3), two(20, 30, CV_8UC2, cv::Scalar::all(0));
  const std::string messages[] = {
      refusal([&] { view_of(cv::Mat()); }),
      refusal([&] { view_of(cv::Mat(), PixelFormat::bgr8); }),
      refusal([&] { view_of(deep); }),
      refusal([&] { view_of(deep, PixelFormat::grey8); }),
      refusal([&] { view_of(floats); }),
      refusal([&] { view_of(floats, PixelFormat::bgr8); }),
      refusal([&] { view_of(cube, PixelFormat::grey8); }),
      refusal([&] { view_of(bgr, PixelFormat::grey8); }),
      refusal([&] { view_of(bgr, PixelFormat::bgra8); }),
      refusal([&] { view_of(bgr, PixelFormat::yuyv8); }),
      refusal([&] { view_of(grey, PixelFormat::bgr8); }),
      refusal([&] { view_of(two, PixelFormat::rgb8); }),
      refusal([&] { view_of(two); }),
      refusal([&] { view_of(cv::Mat(4, 4, CV_8UC(5))); }),
      refusal([&] { view_of(bgr, static_cast<PixelFormat>(7)); }),
  };
  for (const std::string& message : messages) {
    EXPECT_FALSE(message.empty()) << "not refused";
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.rfind("fieldline::view_of: ", 0), 0u) << message;
  }
  EXPECT_NE(messages[2].find("CV_16UC1"), std::string::npos) << messages[2];
  EXPECT_NE(messages[7].find("CV_8UC3"), std::string::npos) << messages[7];
  EXPECT_NE(messages[7].find("grey8"), std::string::npos) << messages[7];
  EXPECT_NE(messages[6].find("3 dimensions"), std::string::npos) << messages[6];
}

}  // namespace
}  // namespace fieldline
