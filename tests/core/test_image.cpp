#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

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
  for (const PixelFormat format : {PixelFormat::grey8, PixelFormat::rgb8, PixelFormat::bgr8, PixelFormat::yuyv8,
                                   PixelFormat::rgba8, PixelFormat::bgra8, PixelFormat::uyvy8}) {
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

TEST(ImageView, NamedConstructorsSetFormatAndPackedOrGivenStride) {
  const std::uint8_t pixels[64] = {};
  const struct {
    ImageView view;
    PixelFormat format;
    int bpp;
  } cases[] = {
      {ImageView::grey8(pixels, 6, 2), PixelFormat::grey8, 1}, {ImageView::rgb8(pixels, 6, 2), PixelFormat::rgb8, 3},
      {ImageView::bgr8(pixels, 6, 2), PixelFormat::bgr8, 3},   {ImageView::rgba8(pixels, 6, 2), PixelFormat::rgba8, 4},
      {ImageView::bgra8(pixels, 6, 2), PixelFormat::bgra8, 4}, {ImageView::yuyv8(pixels, 6, 2), PixelFormat::yuyv8, 2},
      {ImageView::uyvy8(pixels, 6, 2), PixelFormat::uyvy8, 2}};
  for (const auto& c : cases) {
    EXPECT_EQ(c.view.data, pixels);
    EXPECT_EQ(c.view.width, 6);
    EXPECT_EQ(c.view.height, 2);
    EXPECT_EQ(c.view.format, c.format);
    EXPECT_EQ(bytes_per_pixel(c.format), c.bpp);
    EXPECT_EQ(c.view.stride, 6 * c.bpp) << "stride 0 means packed rows";
    EXPECT_NO_THROW(validate_image(c.view));
    const ImageView generic = ImageView::from(pixels, 6, 2, c.format);
    EXPECT_EQ(generic.stride, c.view.stride);
    EXPECT_EQ(generic.format, c.format);
  }
  // A given stride is kept as it is (and checked only by validate_image).
  EXPECT_EQ(ImageView::bgra8(pixels, 3, 2, 30).stride, 30);
  EXPECT_EQ(ImageView::from(pixels, 3, 2, PixelFormat::rgb8, 11).stride, 11);
  EXPECT_THROW(validate_image(ImageView::rgba8(pixels, 3, 2, 11)), std::invalid_argument);
  // Usable in constant expressions, and aggregate initialisation still works.
  constexpr ImageView empty = ImageView::grey8(nullptr, 0, 0);
  static_assert(empty.stride == 0 && empty.format == PixelFormat::grey8, "");
  const ImageView aggregate{pixels, 2, 2, 8, PixelFormat::rgba8};
  EXPECT_EQ(aggregate.stride, 8);
  // Image::view() is packed.
  const Image image(5, 3, PixelFormat::bgra8);
  EXPECT_EQ(image.view().stride, 20);
  EXPECT_EQ(image.view().format, PixelFormat::bgra8);
}

TEST(ValidateImage, NewFormatsAreCheckedLikeTheOthers) {
  const std::uint8_t pixels[64] = {};
  // Four bytes per pixel: a stride of three (an rgb8 row) is short.
  EXPECT_NO_THROW(validate_image(ImageView{pixels, 3, 2, 12, PixelFormat::rgba8}));
  EXPECT_THROW(validate_image(ImageView{pixels, 3, 2, 9, PixelFormat::rgba8}), std::invalid_argument);
  EXPECT_THROW(validate_image(ImageView{pixels, 3, 2, 11, PixelFormat::bgra8}), std::invalid_argument);
  // 4:2:2: an even width only, and two bytes per pixel.
  EXPECT_NO_THROW(validate_image(ImageView{pixels, 4, 2, 8, PixelFormat::uyvy8}));
  EXPECT_THROW(validate_image(ImageView{pixels, 3, 2, 8, PixelFormat::uyvy8}), std::invalid_argument);
  EXPECT_THROW(validate_image(ImageView{pixels, 4, 2, 7, PixelFormat::uyvy8}), std::invalid_argument);
  EXPECT_THROW(validate_image(ImageView{pixels, 3, 2, 8, PixelFormat::yuyv8}), std::invalid_argument);
  try {
    validate_image(ImageView{pixels, 3, 2, 8, PixelFormat::uyvy8});
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("uyvy8"), std::string::npos) << error.what();
  }
}

TEST(ToGrey, NewFormatsGiveTheLumaOrY) {
  // Two pixels, alpha 0 and 255 (ignored); the uyvy8 pair's Y0 = 50, Y1 = 60.
  const std::uint8_t rgba[8] = {10, 20, 30, 0, 255, 0, 0, 255}, bgra[8] = {30, 20, 10, 255, 0, 0, 255, 0};
  const std::uint8_t uyvy[4] = {90, 50, 200, 60};
  Image grey;
  to_grey(ImageView::rgba8(rgba, 2, 1), grey);
  EXPECT_EQ(grey.row(0)[0], 18);
  EXPECT_EQ(grey.row(0)[1], 77);
  to_grey(ImageView::bgra8(bgra, 2, 1), grey);
  EXPECT_EQ(grey.row(0)[0], 18);
  EXPECT_EQ(grey.row(0)[1], 77);
  to_grey(ImageView::uyvy8(uyvy, 2, 1), grey);
  EXPECT_EQ(grey.row(0)[0], 50);
  EXPECT_EQ(grey.row(0)[1], 60);
}

}  // namespace
}  // namespace fieldline
