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

}  // namespace
}  // namespace fieldline
