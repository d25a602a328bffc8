// Every pixel format gives both detectors the same frame: rgb8's pixels as bgr8, rgba8 or bgra8
// give exactly rgb8's result, and as uyvy8 exactly yuyv8's (the same YUV bytes in another order),
// through every read path (columns with the field boundary, whole rows, single pixels on columns
// without a boundary and on the radial pattern's rays, the gradient at a candidate), packed or with
// padded rows.

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "fieldline/truth/suite.hpp"
#include "support/synthetic.hpp"

namespace fieldline {
namespace {

const char* name(PixelFormat format) {
  switch (format) {
    case PixelFormat::grey8: return "grey8";
    case PixelFormat::rgb8: return "rgb8";
    case PixelFormat::bgr8: return "bgr8";
    case PixelFormat::yuyv8: return "yuyv8";
    case PixelFormat::rgba8: return "rgba8";
    case PixelFormat::bgra8: return "bgra8";
    case PixelFormat::uyvy8: return "uyvy8";
  }
  return "?";
}

// Rendered suite scenes (320x200, one per look): lines, the boundary, robots, noise, sun.
std::vector<Image> scenes() {
  PinholeIntrinsics k;
  k.fx = k.fy = 320;
  CameraMount mount;
  mount.height = 0.75;
  mount.pitch = 0.349;
  const PinholeCamera camera = PinholeCamera(k, mount).resized(320, 200);
  const FieldModel field = field_preset("msl");
  std::vector<Image> out;
  for (Look look : all_looks()) {
    const SuiteScene scene = random_scene(field, camera, look, suite_scene_seed(77, static_cast<int>(look), 0), 100);
    out.push_back(render_scene(scene.scene));
  }
  return out;
}

// The same pixels with `padding` bytes after every row, and a view on them by its named constructor.
struct Padded {
  std::vector<std::uint8_t> bytes;
  ImageView view;
};
Padded padded(const Image& image, int padding) {
  Padded p;
  const std::ptrdiff_t stride = image.stride() + padding;
  p.bytes.assign(static_cast<std::size_t>(stride) * image.height(), 0xA5);
  for (int y = 0; y < image.height(); ++y)
    std::memcpy(p.bytes.data() + y * stride, image.row(y), static_cast<std::size_t>(image.stride()));
  p.view = ImageView::from(p.bytes.data(), image.width(), image.height(), image.format(), stride);
  return p;
}

void expect_same(const RobustResult& a, const RobustResult& b, const std::string& what) {
  EXPECT_EQ(a.trigger, b.trigger) << what;
  ASSERT_EQ(a.field_boundary.size(), b.field_boundary.size()) << what;
  for (std::size_t i = 0; i < a.field_boundary.size(); ++i) {
    EXPECT_EQ(a.field_boundary[i].x, b.field_boundary[i].x) << what;
    EXPECT_EQ(a.field_boundary[i].y, b.field_boundary[i].y) << what;
  }
  ASSERT_EQ(a.candidates.size(), b.candidates.size()) << what;
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    const LineCandidate &p = a.candidates[i], &q = b.candidates[i];
    EXPECT_TRUE(p.at.x == q.at.x && p.at.y == q.at.y && p.width == q.width && p.dx == q.dx && p.dy == q.dy &&
                p.contrast == q.contrast && p.scan == q.scan)
        << what << " candidate " << i;
  }
  ASSERT_EQ(a.rejected.size(), b.rejected.size()) << what;
  for (std::size_t i = 0; i < a.rejected.size(); ++i) {
    EXPECT_TRUE(a.rejected[i].at.x == b.rejected[i].at.x && a.rejected[i].at.y == b.rejected[i].at.y &&
                a.rejected[i].reason == b.rejected[i].reason)
        << what << " rejected " << i;
  }
  ASSERT_EQ(a.segments.size(), b.segments.size()) << what;
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    const RobustSegment &p = a.segments[i], &q = b.segments[i];
    EXPECT_TRUE(p.start.x == q.start.x && p.start.y == q.start.y && p.end.x == q.end.x && p.end.y == q.end.y &&
                p.width == q.width && p.support == q.support && p.confidence == q.confidence)
        << what << " segment " << i;
  }
}

void expect_same(const PaperResult& a, const PaperResult& b, const std::string& what) {
  EXPECT_EQ(a.origin, b.origin) << what;
  EXPECT_EQ(a.transitions, b.transitions) << what;
  EXPECT_EQ(a.points, b.points) << what;
  EXPECT_EQ(a.segments, b.segments) << what;
  EXPECT_EQ(a.search_points, b.search_points) << what;
}

// Robust mode's params that take each read path: the default (columns read row by row with the
// boundary, rows whole), luma instead of min(R, G, B), no boundary (columns pixel by pixel), rays.
std::vector<std::pair<std::string, RobustParams>> robust_variants() {
  std::vector<std::pair<std::string, RobustParams>> v;
  v.emplace_back("default", RobustParams{});
  RobustParams luma;
  luma.stripes.signal = ScanSignal::luma;
  v.emplace_back("luma", luma);
  RobustParams no_boundary;
  no_boundary.boundary.enabled = false;
  v.emplace_back("no boundary", no_boundary);
  RobustParams rays;
  rays.scan.pattern = ScanPattern::radial;
  v.emplace_back("radial", rays);
  RobustParams every_second_row;
  every_second_row.scan.column_step = 2;
  v.emplace_back("column_step 2", every_second_row);
  for (auto& [name, params] : v) params.stripes.record_rejected = true;  // the rejections must agree too
  return v;
}

TEST(PixelFormats, RobustModeGivesTheSameResultInEveryFormat) {
  const std::vector<Image> frames = scenes();
  const struct {
    PixelFormat format, same_as;
  } pairs[] = {{PixelFormat::bgr8, PixelFormat::rgb8},
               {PixelFormat::rgba8, PixelFormat::rgb8},
               {PixelFormat::bgra8, PixelFormat::rgb8},
               {PixelFormat::uyvy8, PixelFormat::yuyv8}};
  for (const auto& [variant, params] : robust_variants()) {
    RobustDetector detector(params), reference(params);
    int segments = 0;
    for (std::size_t f = 0; f < frames.size(); ++f) {
      for (const auto& pair : pairs) {
        const Image image = test::in_format(frames[f], pair.format);
        const Image expected_image = test::in_format(frames[f], pair.same_as);
        RobustResult result, expected;
        reference.detect(expected_image.view(), expected);
        detector.detect(image.view(), result);
        const std::string what =
            variant + ", scene " + std::to_string(f) + ", " + name(pair.format) + " vs " + name(pair.same_as);
        expect_same(result, expected, what);
        const Padded p = padded(image, 5);
        detector.detect(p.view, result);
        expect_same(result, expected, what + ", padded rows");
        segments += static_cast<int>(expected.segments.size());
      }
    }
    EXPECT_GT(segments, 20) << variant;  // the scenes do have lines to compare
  }
}

TEST(PixelFormats, PaperModeGivesTheSameResultInEveryFormat) {
  const std::vector<Image> frames = scenes();
  PaperDetector detector, reference;
  const struct {
    PixelFormat format, same_as;
  } pairs[] = {{PixelFormat::bgr8, PixelFormat::rgb8},
               {PixelFormat::rgba8, PixelFormat::rgb8},
               {PixelFormat::bgra8, PixelFormat::rgb8},
               {PixelFormat::grey8, PixelFormat::rgb8},
               {PixelFormat::uyvy8, PixelFormat::yuyv8}};
  int segments = 0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    for (const auto& pair : pairs) {
      const Image image = test::in_format(frames[f], pair.format);
      const Image expected_image = test::in_format(frames[f], pair.same_as);
      PaperResult result, expected;
      reference.detect(expected_image.view(), expected);
      detector.detect(image.view(), result);
      const std::string what = "scene " + std::to_string(f) + ", " + name(pair.format) + " vs " + name(pair.same_as);
      expect_same(result, expected, what);
      const Padded p = padded(image, 3);
      detector.detect(p.view, result);
      expect_same(result, expected, what + ", padded rows");
      segments += static_cast<int>(expected.segments.size());
    }
  }
  EXPECT_GT(segments, 20);
}

}  // namespace
}  // namespace fieldline
