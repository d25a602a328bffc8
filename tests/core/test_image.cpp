#include <gtest/gtest.h>

#include <stdexcept>

#include "fieldline/image.hpp"

namespace fieldline {
namespace {

TEST(Luma, WeightsSumTo256SoBlackAndWhiteAreExact) {
  EXPECT_EQ(luma(0, 0, 0), 0);
  EXPECT_EQ(luma(255, 255, 255), 255);
  // (77*255 + 128) >> 8 = 19763 >> 8 = 77
  EXPECT_EQ(luma(255, 0, 0), 77);
  // (150*255 + 128) >> 8 = 38378 >> 8 = 149
  EXPECT_EQ(luma(0, 255, 0), 149);
  // (29*255 + 128) >> 8 = 7523 >> 8 = 29
  EXPECT_EQ(luma(0, 0, 255), 29);
  // (77*10 + 150*20 + 29*30 + 128) >> 8 = 4768 >> 8 = 18
  EXPECT_EQ(luma(10, 20, 30), 18);
}

TEST(ToGrey, RgbAndBgrGiveTheSameGreyAndStrideIsHonoured) {
  // Two pixels per row, a padded stride of 8 bytes.
  const std::uint8_t rgb[16] = {10, 20, 30, 255, 0, 0, 99, 99, 0, 255, 0, 0, 0, 255, 99, 99};
  const std::uint8_t bgr[16] = {30, 20, 10, 0, 0, 255, 99, 99, 0, 255, 0, 255, 0, 0, 99, 99};
  Image from_rgb, from_bgr;
  to_grey(ImageView{rgb, 2, 2, 8, PixelFormat::rgb8}, from_rgb);
  to_grey(ImageView{bgr, 2, 2, 8, PixelFormat::bgr8}, from_bgr);
  ASSERT_EQ(from_rgb.width(), 2);
  ASSERT_EQ(from_rgb.format(), PixelFormat::grey8);
  const std::uint8_t expected[4] = {18, 77, 149, 29};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(from_rgb.data()[i], expected[i]) << i;
    EXPECT_EQ(from_bgr.data()[i], expected[i]) << i;
  }
}

TEST(ToYuyv, HandComputedPairsAndGuards) {
  // A white and a black pixel, then two red ones; a padded stride of 8 bytes.
  const std::uint8_t rgb[16] = {255, 255, 255, 0, 0, 0, 99, 99, 255, 0, 0, 255, 0, 0, 99, 99};
  Image yuyv;
  to_yuyv(ImageView{rgb, 2, 2, 8, PixelFormat::rgb8}, yuyv);
  ASSERT_EQ(yuyv.format(), PixelFormat::yuyv8);
  // White and black: Y 255 and 0, neutral chroma.
  EXPECT_EQ(yuyv.row(0)[0], 255);
  EXPECT_EQ(yuyv.row(0)[1], 128);
  EXPECT_EQ(yuyv.row(0)[2], 0);
  EXPECT_EQ(yuyv.row(0)[3], 128);
  // Red: Y = luma 77; U = 128 - 0.168736 * 255 = 84.97 -> 85; V = 128 + 127.5 -> 255 (clamped).
  EXPECT_EQ(yuyv.row(1)[0], 77);
  EXPECT_EQ(yuyv.row(1)[1], 85);
  EXPECT_EQ(yuyv.row(1)[2], 77);
  EXPECT_EQ(yuyv.row(1)[3], 255);
  // BGR gives the same, and yuv_to_rgb brings red back within the rounding.
  const std::uint8_t bgr[6] = {0, 0, 255, 0, 0, 255};
  Image from_bgr;
  to_yuyv(ImageView{bgr, 2, 1, 6, PixelFormat::bgr8}, from_bgr);
  EXPECT_EQ(from_bgr.row(0)[1], 85);
  std::uint8_t r, g, b;
  yuv_to_rgb(from_bgr.row(0)[0], from_bgr.row(0)[1], from_bgr.row(0)[3], r, g, b);
  EXPECT_NEAR(r, 255, 2);
  EXPECT_NEAR(g, 0, 2);
  EXPECT_NEAR(b, 0, 2);
  const std::uint8_t grey[4] = {};
  EXPECT_THROW(to_yuyv(ImageView{grey, 2, 2, 2, PixelFormat::grey8}, yuyv), std::invalid_argument);
  EXPECT_THROW(to_yuyv(ImageView{rgb, 1, 2, 8, PixelFormat::rgb8}, yuyv), std::invalid_argument);
}

TEST(ValidateImage, RejectsUnreadableViews) {
  const std::uint8_t pixels[4] = {};
  EXPECT_NO_THROW(validate_image(ImageView{nullptr, 0, 0, 0, PixelFormat::grey8}));
  EXPECT_NO_THROW(validate_image(ImageView{pixels, 2, 2, 2, PixelFormat::grey8}));
  EXPECT_THROW(validate_image(ImageView{nullptr, 2, 2, 2, PixelFormat::grey8}), std::invalid_argument);
  EXPECT_THROW(validate_image(ImageView{pixels, 2, 2, 1, PixelFormat::grey8}), std::invalid_argument);
  EXPECT_THROW(validate_image(ImageView{pixels, 2, 1, 5, PixelFormat::rgb8}), std::invalid_argument);
  EXPECT_THROW(validate_image(ImageView{pixels, -1, 2, 2, PixelFormat::grey8}), std::invalid_argument);
  EXPECT_THROW(validate_image(ImageView{pixels, kMaxImageSide + 1, 1, kMaxImageSide + 1, PixelFormat::grey8}),
               std::invalid_argument);
  EXPECT_THROW(validate_image(ImageView{pixels, kMaxImageSide, kMaxImageSide, kMaxImageSide, PixelFormat::grey8}),
               std::invalid_argument);
}

TEST(Image, ResizeKeepsCapacityAndChecksCaps) {
  Image image(4, 3, PixelFormat::rgb8, 7);
  EXPECT_EQ(image.stride(), 12);
  EXPECT_EQ(image.row(2)[11], 7);
  EXPECT_THROW(Image(-1, 3, PixelFormat::grey8), std::invalid_argument);
  EXPECT_THROW(Image(kMaxImageSide + 1, 1, PixelFormat::grey8), std::invalid_argument);
}


// Hardening (issue 13), defect 6: 0x0 images are valid and empty, with no memset on a null
// pointer (caught by -fsanitize=undefined's nonnull-attribute check).
TEST(Image, ZeroByZeroImagesAreEmptyWithoutUndefinedBehaviour) {
  for (const PixelFormat format : {PixelFormat::grey8, PixelFormat::rgb8, PixelFormat::bgr8, PixelFormat::yuyv8}) {
    const Image empty(0, 0, format, 7);
    EXPECT_TRUE(empty.empty());
    EXPECT_NO_THROW(validate_image(empty.view()));
    const Image flat(0, 5, format, 7);
    EXPECT_TRUE(flat.empty());
    Image grey;
    EXPECT_NO_THROW(to_grey(empty.view(), grey));
    EXPECT_TRUE(grey.empty());
  }
}

// Defect 13 (last part): a PixelFormat value outside the enum is rejected, not read as 3 bytes.
TEST(Image, UnknownPixelFormatIsRejected) {
  const auto unknown = static_cast<PixelFormat>(7);
  const std::uint8_t pixels[64] = {};
  EXPECT_THROW(validate_image(ImageView{pixels, 2, 2, 8, unknown}), std::invalid_argument);
  EXPECT_THROW(Image(2, 2, unknown), std::invalid_argument);
  EXPECT_THROW(bytes_per_pixel(unknown), std::invalid_argument);
  Image grey;
  EXPECT_THROW(to_grey(ImageView{pixels, 2, 2, 8, unknown}, grey), std::invalid_argument);
}

}  // namespace
}  // namespace fieldline
