// The cnc-msl team's real calibration-carpet images (data/calibration/cnc-msl, MIT): rings at
// 1.0 .. 7.0 m around the robot, seen in the mirror.

#include <gtest/gtest.h>

#include <cmath>

#include "fieldline/geometry/omni_calibration.hpp"
#include "fieldline/io/image_file.hpp"

namespace fieldline {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::vector<double> kRingDistances = {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 7.0};  // CarpetCalibrator.conf

Image load(const char* name) {
  Image image = io::read_image(std::string(FIELDLINE_DATA_DIR) + "/calibration/cnc-msl/" + name);
  Image grey;
  to_grey(image.view(), grey);
  return grey;
}

RingSearchParams search() {
  RingSearchParams params;
  params.max_radius = 195;  // the carpet's outer edge; beyond it the mirror shows the room
  return params;
}

// Twelve 30-degree sectors; even ones build the table, odd ones check it.
std::vector<std::pair<double, double>> sectors(int parity) {
  std::vector<std::pair<double, double>> out;
  for (int s = parity; s < 12; s += 2) out.push_back({s * kPi / 6, (s + 1) * kPi / 6});
  return out;
}

TEST(OmniCalibration, SyntheticRingsAreFoundAtTheirRadii) {
  Image image(201, 201, PixelFormat::grey8, 30);
  const std::vector<double> radii = {40.0, 62.5, 80.0};
  for (int y = 0; y < 201; ++y) {
    for (int x = 0; x < 201; ++x) {
      const double r = std::hypot(x - 101.0, y - 99.0);  // centre off the image centre
      for (double ring : radii)
        if (std::abs(r - ring) <= 1.5) image.row(y)[x] = 220;
    }
  }
  RingSearchParams params;
  params.min_radius = 20;
  params.max_radius = 95;
  const auto [cu, cv] = refine_ring_centre(image.view(), 100, 100, params);
  EXPECT_NEAR(cu, 101, 0.3);
  EXPECT_NEAR(cv, 99, 0.3);
  const auto found = find_ring_radii(radial_profile(image.view(), cu, cv, params), params);
  ASSERT_EQ(found.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(found[i], radii[i], 0.5);
}

TEST(OmniCalibration, TableFromHalfTheCarpetMapsTheOtherHalfsRingsToTheirDistances) {
  const Image grey = load("CarpetCalibImage.png");
  const RingSearchParams params = search();
  const auto [cu, cv] = refine_ring_centre(grey.view(), 229.5, 229.5, params);
  const auto build_rings = find_ring_radii(radial_profile(grey.view(), cu, cv, params, sectors(0)), params);
  ASSERT_EQ(build_rings.size(), kRingDistances.size());
  const OmniCamera camera(omni_calibration_from_rings(build_rings, kRingDistances, cu, cv, 460, 460));
  const auto check_rings = find_ring_radii(radial_profile(grey.view(), cu, cv, params, sectors(1)), params);
  ASSERT_EQ(check_rings.size(), kRingDistances.size());
  for (std::size_t i = 0; i < check_rings.size(); ++i) {
    const auto distance = camera.distance_at_radius(check_rings[i]);
    ASSERT_TRUE(distance);
    // Within 2 % of the ring's true distance (the far rings are only ~3.5 px apart).
    EXPECT_NEAR(*distance, kRingDistances[i], 0.02 * kRingDistances[i]) << "ring " << i;
  }
  // Monotonic and steep far out: the 5, 6 and 7 m rings lie within 8 px.
  EXPECT_LT(build_rings[8] - build_rings[6], 8.0);
}

TEST(OmniCalibration, TheSameTableMapsTheSecondRobotsRings) {
  // Robot "nase" has the same mirror design; its 6 m ring is not resolved (3 px from its
  // neighbours at ~5 grey levels of contrast), so its eight rings are the other eight distances.
  const RingSearchParams params = search();
  const Image first = load("CarpetCalibImage.png");
  const auto [cu, cv] = refine_ring_centre(first.view(), 229.5, 229.5, params);
  const auto rings = find_ring_radii(radial_profile(first.view(), cu, cv, params), params);
  const OmniCamera camera(omni_calibration_from_rings(rings, kRingDistances, cu, cv, 460, 460));

  const Image second = load("nase_CarpetCalibImage.png");
  const auto [nu, nv] = refine_ring_centre(second.view(), 229.5, 229.5, params);
  const auto nase = find_ring_radii(radial_profile(second.view(), nu, nv, params), params);
  ASSERT_EQ(nase.size(), 8u);
  const std::vector<double> expected = {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 7.0};
  for (std::size_t i = 0; i < nase.size(); ++i) {
    EXPECT_NEAR(*camera.distance_at_radius(nase[i]), expected[i], 0.05 * expected[i]) << "ring " << i;
  }
}

}  // namespace
}  // namespace fieldline
