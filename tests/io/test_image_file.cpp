#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "fieldline/io/image_file.hpp"
#include "support/synthetic.hpp"

namespace fieldline::io {
namespace {

std::vector<std::uint8_t> bytes_of(const std::string& text) { return {text.begin(), text.end()}; }

Image decode(const std::vector<std::uint8_t>& bytes) { return decode_image(bytes.data(), bytes.size()); }

std::string decode_error(const std::vector<std::uint8_t>& bytes) {
  try {
    decode(bytes);
  } catch (const ImageFileError& error) {
    return error.what();
  }
  return "(no error)";
}

Image gradient(int width, int height, PixelFormat format) {
  Image image(width, height, format);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width * bytes_per_pixel(format); ++x) image.row(y)[x] = static_cast<std::uint8_t>(x * 7 + y * 13);
  return image;
}

bool same_pixels(const Image& a, const Image& b) {
  return a.width() == b.width() && a.height() == b.height() && a.format() == b.format() &&
         std::equal(a.data(), a.data() + a.stride() * a.height(), b.data());
}

TEST(Sniff, ByFirstBytesNotByName) {
  EXPECT_EQ(sniff_format(bytes_of("P5\n1 1\n255\nx").data(), 12), FileFormat::pnm);
  EXPECT_EQ(sniff_format(bytes_of("P7\n").data(), 3), FileFormat::unknown);
  EXPECT_EQ(sniff_format(bytes_of("Px").data(), 2), FileFormat::unknown);
  const auto png = encode_png(gradient(3, 2, PixelFormat::grey8).view());
  EXPECT_EQ(sniff_format(png.data(), png.size()), FileFormat::png);
  const auto jpeg = encode_jpeg(gradient(8, 8, PixelFormat::rgb8).view());
  EXPECT_EQ(sniff_format(jpeg.data(), jpeg.size()), FileFormat::jpeg);
}

TEST(Pnm, BinaryAndAsciiGreyAndColour) {
  // P5 with a comment in the header.
  std::vector<std::uint8_t> p5 = bytes_of("P5\n# made by hand\n3 2\n255\n");
  for (int v : {0, 10, 20, 30, 40, 255}) p5.push_back(static_cast<std::uint8_t>(v));
  const Image grey = decode(p5);
  ASSERT_EQ(grey.format(), PixelFormat::grey8);
  ASSERT_EQ(grey.width(), 3);
  ASSERT_EQ(grey.height(), 2);
  EXPECT_EQ(grey.row(1)[2], 255);
  EXPECT_EQ(grey.row(1)[0], 30);

  const Image ascii = decode(bytes_of("P2 3 2 255  0 10 20\n30 40 255\n"));
  EXPECT_TRUE(same_pixels(ascii, grey));

  const Image colour = decode(bytes_of("P3\n1 1\n15\n15 0 5\n"));
  ASSERT_EQ(colour.format(), PixelFormat::rgb8);
  // 15 -> 255, 0 -> 0, 5 -> (5 * 255 + 7) / 15 = 85
  EXPECT_EQ(colour.data()[0], 255);
  EXPECT_EQ(colour.data()[1], 0);
  EXPECT_EQ(colour.data()[2], 85);

  const Image image = gradient(5, 4, PixelFormat::rgb8);
  EXPECT_TRUE(same_pixels(decode(encode_pnm(image.view())), image));
}

TEST(Pnm, SixteenBitSamplesScaleTo8Bit) {
  std::vector<std::uint8_t> p5 = bytes_of("P5 3 1 65535\n");
  for (int b : {0x00, 0x00, 0x80, 0x00, 0xFF, 0xFF}) p5.push_back(static_cast<std::uint8_t>(b));
  const Image image = decode(p5);
  EXPECT_EQ(image.data()[0], 0);
  // 32768 * 255 / 65535 = 127.50 -> (32768 * 255 + 32767) / 65535 = 128
  EXPECT_EQ(image.data()[1], 128);
  EXPECT_EQ(image.data()[2], 255);
  // maxval 1000, ASCII: 500 -> (500 * 255 + 500) / 1000 = 128
  EXPECT_EQ(decode(bytes_of("P2 1 1 1000 500")).data()[0], 128);
}

TEST(Pnm, BadHeadersAndTruncation) {
  EXPECT_NE(decode_error(bytes_of("P5 2 2 0\n    ")).find("maxval 0"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 2 2 70000\n    ")).find("maxval"), std::string::npos);
  // The header says 4x4 but only 3 bytes follow.
  EXPECT_NE(decode_error(bytes_of("P5 4 4 255\nabc")).find("truncated"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 0 4 255\n")).find("zero width or height"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 4 0 255\n")).find("zero width or height"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 20000 2 255\n")).find("exceeds the cap"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 16000 16000 255\n")).find("exceeds the cap"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 4")).find("truncated PNM header"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 x 4 255\n")).find("not a number"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P2 2 1 255 7")).find("pixel sample"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P2 1 1 9 10")).find("exceeds maxval"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 1 1 255\n")).find("truncated"), std::string::npos);
}

TEST(Png, RoundTripGreyAndColour) {
  for (PixelFormat format : {PixelFormat::grey8, PixelFormat::rgb8}) {
    const Image image = gradient(17, 9, format);
    EXPECT_TRUE(same_pixels(decode(encode_png(image.view())), image));
  }
  // bgr8 is stored as RGB.
  const std::uint8_t bgr[3] = {1, 2, 3};
  const Image decoded = decode(encode_png(ImageView{bgr, 1, 1, 3, PixelFormat::bgr8}));
  EXPECT_EQ(decoded.data()[0], 3);
  EXPECT_EQ(decoded.data()[2], 1);
}

TEST(Png, TruncatedOrCorrupt) {
  const auto png = encode_png(test::noise_image(64, 64, 3).view());
  for (std::size_t keep : {std::size_t{8}, std::size_t{20}, std::size_t{40}, png.size() / 2, png.size() - 12}) {
    const std::vector<std::uint8_t> cut(png.begin(), png.begin() + static_cast<std::ptrdiff_t>(keep));
    EXPECT_NE(decode_error(cut).find("PNG"), std::string::npos) << keep;
  }
}

TEST(Jpeg, RoundTripIsCloseAndTruncationIsAnError) {
  const Image image = test::rectangle_image(64, 48, 16, 16, 47, 31, 40, 200);
  const Image decoded = decode(encode_jpeg(image.view(), 95));
  ASSERT_EQ(decoded.format(), PixelFormat::grey8);
  ASSERT_EQ(decoded.width(), 64);
  EXPECT_NEAR(decoded.row(24)[32], 200, 6);
  EXPECT_NEAR(decoded.row(2)[2], 40, 6);
  const Image colour = decode(encode_jpeg(gradient(32, 16, PixelFormat::rgb8).view()));
  EXPECT_EQ(colour.format(), PixelFormat::rgb8);

  const auto jpeg = encode_jpeg(test::noise_image(64, 64, 4).view());
  for (std::size_t keep : {std::size_t{3}, std::size_t{100}, jpeg.size() / 2, jpeg.size() - 2}) {
    const std::vector<std::uint8_t> cut(jpeg.begin(), jpeg.begin() + static_cast<std::ptrdiff_t>(keep));
    EXPECT_NE(decode_error(cut).find("JPEG"), std::string::npos) << keep;
  }
}

TEST(ReadImage, FileProblemsHaveClearMessages) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fieldline_io_test";
  std::filesystem::create_directories(dir);
  const auto message = [](const std::string& path) {
    try {
      read_image(path);
    } catch (const ImageFileError& error) {
      return std::string(error.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message((dir / "missing.png").string()), "no such file");
  EXPECT_EQ(message(dir.string()), "is a directory, not an image file");
  std::ofstream(dir / "empty.pgm").close();
  EXPECT_EQ(message((dir / "empty.pgm").string()), "file is empty");
  std::ofstream(dir / "text.png") << "hello, I am not an image";
  EXPECT_NE(message((dir / "text.png").string()).find("unknown image format"), std::string::npos);
  // A PNG named .jpg is read as PNG.
  const auto png = encode_png(gradient(4, 4, PixelFormat::grey8).view());
  std::ofstream(dir / "really_png.jpg", std::ios::binary).write(reinterpret_cast<const char*>(png.data()),
                                                                static_cast<std::streamsize>(png.size()));
  EXPECT_EQ(read_image((dir / "really_png.jpg").string()).width(), 4);
}

}  // namespace
}  // namespace fieldline::io
